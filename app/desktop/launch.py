"""Open the window, the sound and the study database, and run one participant's session."""

from __future__ import annotations

from collections.abc import Callable
from contextlib import ExitStack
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
    render_scale : float or None
        The agent's internal resolution as a share of the window's (None: adaptive).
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
    render_scale: float | None = None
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
    with ExitStack() as stack:
        app = _open(config, participant, database, options, stack, stand_in=stand_in)
        if not options.setup:
            app.mode = "preparing"
        outcome = app.run(hook)
        runner = app.runner
        return DesktopResult(
            outcome,
            app.setup.participant,
            app.setup.db.path,
            runner.answers_saved if runner else 0,
            runner.machine.start_position if runner else 0,
        )


def _open(
    config: StudyConfig,
    participant: str,
    database: Path,
    options: DesktopOptions,
    stack: ExitStack,
    *,
    stand_in: StandInFactory | None,
) -> DesktopApp:
    """The database, the window, its GUI and the sound, each closed by ``stack`` (in reverse)."""
    from app.agent.model import build_agent
    from app.desktop.gui import Gui
    from app.desktop.setup import SetupState
    from app.desktop.sound import Sound
    from app.render.window import Window, WindowOptions

    model = build_agent(config.agent.style)
    opened = StudyDatabase(database, study=config.name)
    setups: list[SetupState] = []

    def close_database() -> None:
        # The setup screen may switch to another database (closing this one): the one in use.
        (setups[0].db if setups else opened).close()

    stack.callback(close_database)
    window = Window(
        model,
        WindowOptions(
            size=options.size,
            fullscreen=options.fullscreen,
            vsync=options.vsync,
            render_scale=options.render_scale,
        ),
    )
    stack.callback(window.close)
    gui = Gui(window)
    stack.callback(gui.close)
    audio = config.audio
    sound = Sound(
        audio.output_device, audio.input_device,
        sample_rate=audio.output_rate, frame_ms=config.listener.frame_ms,
    )  # fmt: skip
    stack.callback(sound.close)
    setups.append(SetupState(config, opened, participant, sound, fullscreen=options.fullscreen))
    return DesktopApp(
        window, gui, model, setups[0], cache=SpeechCache(options.cache), redo=options.redo,
        max_trials=options.max_trials, stand_in=stand_in,
    )  # fmt: skip
