"""The desktop experiment: the agent in a glfw window with ImGui screens over it.

Public API
----------
run_desktop, DesktopOptions, DesktopResult
    One participant's session in a window (``laughlab run``).
DesktopApp
    The window's loop (setup screen, then the session), with a per-frame hook for tests.
SessionRunner
    Drives :class:`experiment.session.Session` from the window: screens, speech, reactions,
    timers, the listener, the database.
LiveAgent, Cue
    Idle motion plus the current performance, as a pose at any instant.
"""

from app.desktop.app import DesktopApp
from app.desktop.launch import DesktopOptions, DesktopResult, run_desktop
from app.desktop.performer import Cue, LiveAgent
from app.desktop.runner import SessionRunner

__all__ = [
    "Cue",
    "DesktopApp",
    "DesktopOptions",
    "DesktopResult",
    "LiveAgent",
    "SessionRunner",
    "run_desktop",
]
