"""The window of ``laughlab demo``: the agent tells a riddle and laughs, then listens to one.

Participant ``demo`` of ``assets/studies/demo-en.toml`` runs two trials of the real session in
the desktop window, with no setup screen: the agent tells a riddle and laughs at its end (SL),
then the user tells one into the microphone and the agent laughs when the listener hears the
end of the answer (LL); each is followed by the questionnaire, and a short goodbye closes the
window by itself. Every run starts afresh (``redo``), into ``OUT/demo-window.db``.

Without a microphone a :class:`RecordedParticipant` tells the user's riddle: an espeak-ng voice
other than the agent's, played to the room and fed at its playback pace to the same listener,
so the agent still laughs at the end of the answer, not on a timer.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from app.demo.studies import DEMO_STUDY
from app.desktop.app import DesktopApp
from app.desktop.launch import DesktopOptions, run_desktop
from app.desktop.media import resample
from app.desktop.sound import Sound
from experiment.config import Riddle, StudyConfig, load_config
from experiment.listener import SAMPLE_RATE
from experiment.simulate import Telling, tell_riddle
from experiment.speech import SpeechCache

PARTICIPANT = "demo"
TRIALS = 2
"""The demo ends after the agent's riddle (SL) and the user's (LL)."""
GOODBYE_S = 4.0
"""How long the goodbye stays before the window closes by itself."""
DATABASE = "demo-window.db"

RECORDED_INSTRUCTION = (
    "Your turn to tell a riddle! There is no microphone here, so a recorded participant will "
    "tell this one to the character for you. Listen, and watch how the character reacts. "
    "Click OK to hear it."
)
RECORDED_CAPTION = "A recorded participant is telling the character this riddle…"

TELLING_RATE = 160
"""Words per minute of the recorded participant."""
TELLING_PAUSE_S = 1.5
"""Silence between the recorded question and its answer (longer than the listener's pause)."""


def teller_voice(config: StudyConfig) -> str:
    """The recorded participant's voice: the first simulation voice unlike the agent's."""
    agent = config.voice.voice
    others = [voice for voice in config.simulation.voices if voice != agent]
    return others[0] if others else f"{config.language}+m1"


class RecordedParticipant:
    """Tells the participant's riddles when there is no microphone (a :class:`StandIn`).

    Each riddle is recorded beforehand (espeak-ng, cached): a short lead, the question, a pause
    of :data:`TELLING_PAUSE_S`, the answer, a quiet tail.

    Parameters
    ----------
    config : StudyConfig
    sound : Sound
        Plays the recording and hears it (:meth:`Sound.tell`).
    cache : SpeechCache
    """

    instruction = RECORDED_INSTRUCTION
    caption = RECORDED_CAPTION

    def __init__(self, config: StudyConfig, sound: Sound, cache: SpeechCache) -> None:
        self.sound = sound
        self.voice = teller_voice(config)
        self.recordings: dict[str, tuple[np.ndarray, Telling]] = {}
        for index, riddle in enumerate(config.riddles):
            telling = tell_riddle(
                riddle, cache=cache, voice=self.voice, rate=TELLING_RATE,
                pause_s=TELLING_PAUSE_S, lead_s=0.4, noise_dbfs=-70.0,
                rng=np.random.default_rng(index),
            )  # fmt: skip
            heard = np.frombuffer(telling.pcm, dtype="<i2") / 32768.0
            self.recordings[riddle.id] = (resample(heard, SAMPLE_RATE, sound.sample_rate), telling)
        self.told: list[Telling] = []
        """The recordings told so far, in order (where their answers truly end)."""

    def tell(self, riddle: Riddle) -> None:
        samples, telling = self.recordings[riddle.id]
        self.sound.tell(samples, telling.pcm)
        self.told.append(telling)

    def stop(self) -> None:
        self.sound.stop_telling()


class GoodbyeCloser:
    """Frame hook: closes the window ``seconds`` after the session has finished."""

    def __init__(self, seconds: float = GOODBYE_S) -> None:
        self.seconds = seconds
        self.finished_at: float | None = None

    def __call__(self, app: DesktopApp) -> None:
        runner = app.runner
        if runner is None or not runner.finished or app.asking_to_stop:
            return
        now = app.clock.now()
        if self.finished_at is None:
            self.finished_at = now
        elif now - self.finished_at >= self.seconds:
            app.request_stop()  # a finished session closes without asking


def run_window_demo(
    out: Path,
    *,
    config: StudyConfig | None = None,
    cache: Path | None = None,
    vsync: bool = True,
    hook: Callable[[DesktopApp], None] | None = None,
) -> int:
    """Run the demo in a window; 0 when it ran to its end, 1 when it was stopped.

    Parameters
    ----------
    out : Path
        Folder of the demo's database (``demo-window.db``), created if missing.
    config : StudyConfig or None
        The demo study (default :data:`DEMO_STUDY`).
    cache : Path or None
        Speech cache (default ``~/.cache/laughlab/speech``).
    vsync : bool
        Swap on the display's refresh (off in tests).
    hook : callable or None
        Runs once per frame before the swap, after the demo's own.
    """
    from app.commands.simulate import default_cache

    study = config if config is not None else load_config(DEMO_STUDY)
    speech = cache if cache is not None else default_cache()
    out.mkdir(parents=True, exist_ok=True)
    options = DesktopOptions(cache=speech, vsync=vsync, setup=False, redo=True, max_trials=TRIALS)
    closer = GoodbyeCloser()

    def each_frame(app: DesktopApp) -> None:
        closer(app)
        if hook is not None:
            hook(app)

    def recorded(sound: Sound) -> RecordedParticipant:
        return RecordedParticipant(study, sound, SpeechCache(speech))

    result = run_desktop(
        study, PARTICIPANT, out / DATABASE, options, hook=each_frame, stand_in=recorded
    )
    print(f"laughlab demo: {result.outcome}, {result.answers} answers in {result.database}")
    return 0 if result.outcome == "completed" else 1
