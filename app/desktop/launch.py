"""Open the window, the sound and the study database, and run one participant's session."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from app.desktop.app import DesktopApp, Outcome
from app.desktop.runner import StandInFactory
from experiment.config import StudyConfig
from experiment.speech import SpeechCache
from experiment.storage import StudyDatabase


@dataclass(frozen=True, slots=True)
class DesktopOptions:
    """How to run the window.

    Attributes
    ----------
    size : (int, int)
        Window size in pixels when not fullscreen.
    fullscreen : bool
        Fill the primary monitor from the start (F11 toggles it).
    vsync : bool
        Swap on the display's refresh (off: as fast as possible, for benchmarks).
    setup : bool
        Show the experimenter's setup screen first (off: start the session at once).
    redo : bool
        Run a participant who has finished again (their answers are set aside first).
    cache : Path
        Folder of the synthesized speech.
    max_trials : int or None
        End with the goodbye after this many trials (None: all of the plan's).
    """

    cache: Path
    size: tuple[int, int] = (1280, 720)
    fullscreen: bool = False
    vsync: bool = True
    setup: bool = True
    redo: bool = False
    max_trials: int | None = None


@dataclass(frozen=True, slots=True)
class DesktopResult:
    """How a session in the window ended."""

    outcome: Outcome
    participant: str
    database: Path
    answers: int
    """Answers committed during this run."""
    start_position: int
    """The trial this run started at (> 1 when it resumed)."""


def run_desktop(
    config: StudyConfig,
    participant: str,
    database: Path,
    options: DesktopOptions,
    *,
    hook: Callable[[DesktopApp], None] | None = None,
    stand_in: StandInFactory | None = None,
) -> DesktopResult:
    """Run ``participant``'s session of ``config`` in a window, storing into ``database``.

    ``hook`` runs once per frame, before the swap; ``stand_in`` makes who tells the
    participant's riddles if the session starts without a microphone.

    Raises
    ------
    ExperimentError
        The database cannot be used (another study's, damaged, locked).
    CommandError
        No display or no OpenGL 3.3 context.
    """
    from app.agent.model import build_agent
    from app.desktop.gui import Gui
    from app.desktop.setup import SetupState
    from app.desktop.sound import Sound
    from app.render.window import Window, WindowOptions

    model = build_agent()
    # The window first: without a display nothing is created (no database either).
    window = Window(
        model, WindowOptions(size=options.size, fullscreen=options.fullscreen, vsync=options.vsync)
    )
    try:
        db = StudyDatabase(database, study=config.name)
    except BaseException:
        window.close()
        raise
    try:
        gui = Gui(window)
        audio = config.audio
        sound = Sound(
            audio.output_device, audio.input_device,
            sample_rate=audio.output_rate, frame_ms=config.listener.frame_ms,
        )  # fmt: skip
        setup = SetupState(config, db, participant, sound, fullscreen=options.fullscreen)
        try:
            app = DesktopApp(
                window, gui, model, setup, cache=SpeechCache(options.cache), redo=options.redo,
                max_trials=options.max_trials, stand_in=stand_in,
            )  # fmt: skip
            if not options.setup:
                app.mode = "preparing"
            outcome = app.run(hook)
            runner = app.runner
            return DesktopResult(
                outcome,
                setup.participant,
                setup.db.path,
                runner.answers_saved if runner else 0,
                runner.machine.start_position if runner else 0,
            )
        finally:
            sound.close()
            gui.close()
            db = setup.db
    finally:
        db.close()
        window.close()
