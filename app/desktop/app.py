"""The desktop experiment's main loop: setup, then one participant's session, in one window.

Each frame: ImGui's screens (setup, or the participant's screen of the moment), the
experimenter's keys, the session's timers and microphone, then the agent at the current time,
the screens over it, and the swap. ``hook`` (tests, benchmarks) runs just before the swap, where
the back buffer holds the finished frame.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from app.agent.model import AgentModel
from app.desktop.gui import Frame, Gui
from app.desktop.media import prepare_media
from app.desktop.performer import LiveAgent
from app.desktop.questionnaire import QuestionnaireState, questionnaire
from app.desktop.runner import SessionRunner, StandInFactory
from app.desktop.screens import AGENT_SHARE, ScreenLayout, abort_confirmation, message, riddle_card
from app.desktop.setup import SetupState, draw_setup
from app.desktop.widgets import font, panel, wrapped
from app.render.camera import Camera, preset
from app.render.clock import Clock, WallClock
from app.render.window import Window
from experiment import session
from experiment.speech import SpeechCache
from experiment.storage import open_participant
from synthesis.bundle import default_model

Mode = Literal["setup", "preparing", "session", "closed"]
Outcome = Literal["completed", "aborted", "cancelled"]
"""How the window closed: the session finished, was stopped midway, or never started."""


@dataclass(frozen=True, slots=True)
class FramedCamera(Camera):
    """A camera whose picture is shifted sideways by ``shift`` (NDC units: 1 = half a width)."""

    shift: float = 0.0

    def view_projection(self, aspect: float) -> np.ndarray:
        move = np.eye(4)
        move[0, 3] = self.shift
        return move @ self.projection(aspect) @ self.view()


class DesktopApp:
    """The window's loop over the setup screen and the session.

    Parameters
    ----------
    window : Window
    gui : Gui
    model : AgentModel
    setup : SetupState
    cache : SpeechCache
    redo : bool
        Run a finished participant again (their earlier answers are set aside).
    max_trials : int or None
        End the session (goodbye) after this many trials instead of the plan's four.
    stand_in : callable or None
        Makes who tells the participant's riddles when the session starts without a microphone.
    clock : Clock or None
        The session's time, read once per frame for the idle motion and given to the session's
        runner for its timers (default: the wall clock; tests may step it).
    playback : Clock or None
        Seconds into the agent's current cue (default: the sound's playback position,
        ``setup.sound.clock``, so the face stays on the sound it hears).
    """

    def __init__(
        self,
        window: Window,
        gui: Gui,
        model: AgentModel,
        setup: SetupState,
        *,
        cache: SpeechCache,
        redo: bool = False,
        max_trials: int | None = None,
        stand_in: StandInFactory | None = None,
        clock: Clock | None = None,
        playback: Clock | None = None,
    ) -> None:
        self.window, self.gui, self.setup, self.cache, self.redo = window, gui, setup, cache, redo
        self.max_trials, self.stand_in = max_trials, stand_in
        self.agent = LiveAgent(model)
        self.camera = preset("front")
        self.mode: Mode = "setup"
        self.outcome: Outcome = "cancelled"
        self.runner: SessionRunner | None = None
        self.asking_to_stop = False
        self.frames = 0
        self.frame = Frame()
        self.clock: Clock = clock if clock is not None else WallClock()
        self.playback = playback
        self._origin = self.clock.now()
        self._last = self._origin
        self._framing = 0.0

    def screenshot(self) -> np.ndarray:
        """The finished frame as RGB [shape=(H, W, 3)], top row first (from ``hook``)."""
        image = self.window.screenshot()
        _ = self.window.ctx.error  # reading the default framebuffer after ImGui flags a stale error
        return image

    @property
    def layout(self) -> ScreenLayout:
        return ScreenLayout(self.window.framebuffer_size)

    @property
    def fullscreen(self) -> bool:
        import glfw

        return glfw.get_window_monitor(self.window.handle) is not None

    def run(self, hook: Callable[[DesktopApp], None] | None = None) -> Outcome:
        """Show frames until the session ends and the experimenter closes, or it is stopped."""
        while self.mode != "closed":
            self.step(hook)
        return self.outcome

    def step(self, hook: Callable[[DesktopApp], None] | None = None) -> None:
        """One frame."""
        import glfw

        if self.window.should_close():
            glfw.set_window_should_close(self.window.handle, False)
            self.request_stop()
        self.frame = self.gui.new_frame()
        self._screens()
        if not self.asking_to_stop:
            self._keys()
        if self.runner is not None and self.mode == "session":
            self.runner.update()
        self.gui.prepare()
        self._draw_agent()
        self.gui.render()
        if hook is not None:
            hook(self)
        self.window.swap()
        self.frames += 1
        if self.mode == "preparing":
            self._start_session()

    def _screens(self) -> None:
        frame, fonts, layout = self.frame, self.gui.fonts, self.layout
        if self.asking_to_stop:
            answered = self._answered()
            choice = abort_confirmation(frame, fonts, layout, answered)
            if choice == "abort":
                self._close("aborted")
            elif choice == "continue":
                self.asking_to_stop = False
            return
        if self.mode == "setup":
            if draw_setup(frame, fonts, layout, self.setup):
                self._set_fullscreen(self.setup.fullscreen)
                self.mode = "preparing"
        elif self.mode == "preparing":
            with panel("preparing", layout.panel, fit=True), font(fonts.regular, fonts.body):
                wrapped("Preparing the session…")
        elif self.runner is not None:
            self._participant_screen(self.runner)

    def _answered(self) -> int:
        """Answers the participant has in the database (earlier runs included)."""
        participant = self.setup.participant
        return sum(row[0] == participant for row in self.setup.db.responses())

    def _participant_screen(self, runner: SessionRunner) -> None:
        frame, fonts, layout = self.frame, self.gui.fonts, self.layout
        screen = runner.screen
        if isinstance(screen, session.ShowMessage):
            if message(frame, fonts, layout, screen.text, screen.ok) and screen.ok is not None:
                runner.ok()
        elif isinstance(screen, session.ShowRiddle):
            if riddle_card(frame, fonts, layout, screen):
                runner.ok()
        elif isinstance(screen, QuestionnaireState):
            given = questionnaire(frame, fonts, layout, screen)
            if given.choice is not None:
                runner.answer(*given.choice)
            if given.next:
                runner.ok()
        elif runner.telling and runner.stand_in is not None:
            self._caption(runner.stand_in.caption)

    def _caption(self, text: str) -> None:
        """A line under the agent's face (the agent stays centred and in view)."""
        width, height = self.layout.size
        rect = (width * 0.2, height * 0.80, width * 0.6, height * 0.16)
        with panel("caption", rect, fit=True), font(self.gui.fonts.regular, self.gui.fonts.body):
            wrapped(text)

    def _keys(self) -> None:
        from imgui_bundle import imgui

        io = imgui.get_io()
        pressed = lambda key: imgui.is_key_pressed(key, False)  # noqa: E731
        if pressed(imgui.Key.escape) or (io.key_ctrl and pressed(imgui.Key.q)):
            self.request_stop()
        elif pressed(imgui.Key.f11):
            self._set_fullscreen(not self.fullscreen)
        elif self.runner is not None and io.key_ctrl and pressed(imgui.Key.r):
            self.runner.react_now()
        elif self.runner is not None and io.key_ctrl and pressed(imgui.Key.k):
            self.runner.skip()

    def request_stop(self) -> None:
        """Esc, Ctrl+Q or the window's close button: ask first while a session is under way."""
        if self.mode == "setup":
            self._close("cancelled")
        elif self.runner is not None and self.runner.finished:
            self._close("completed")
        else:
            self.asking_to_stop = True

    def _close(self, outcome: Outcome) -> None:
        if self.runner is not None:
            self.runner.close(completed=outcome == "completed")
        self.outcome, self.mode = outcome, "closed"

    def _start_session(self) -> None:
        setup = self.setup
        plan, start = open_participant(setup.db, setup.config, setup.participant, redo=self.redo)
        if self.max_trials is not None:
            plan = replace(plan, trials=plan.trials[: self.max_trials])
        media = prepare_media(
            setup.config, plan, self.cache, model=default_model(),
            sample_rate=setup.sound.sample_rate,
        )  # fmt: skip
        sound = setup.sound
        stand_in = self.stand_in(sound) if self.stand_in and sound.microphone is None else None
        self.runner = SessionRunner(
            setup.config, setup.db, plan, start_position=start, media=media,
            sound=sound, agent=self.agent, clock=self.clock, playback=self.playback,
            stand_in=stand_in,
        )  # fmt: skip
        self.mode = "session"
        self.runner.begin()

    def _set_fullscreen(self, on: bool) -> None:
        import glfw

        handle = self.window.handle
        if on == self.fullscreen:
            return
        if on:
            monitor = glfw.get_primary_monitor()
            mode = glfw.get_video_mode(monitor)
            glfw.set_window_monitor(
                handle, monitor, 0, 0, mode.size.width, mode.size.height, mode.refresh_rate
            )
        else:
            glfw.set_window_monitor(handle, None, 40, 40, 1280, 720, 0)  # type: ignore[arg-type]

    def _panel_shown(self) -> bool:
        if self.mode != "session" or self.asking_to_stop:
            return True
        return self.runner is not None and self.runner.screen is not None

    def _draw_agent(self) -> None:
        now = self.clock.now()
        target = 1.0 if self._panel_shown() else 0.0
        # The agent glides aside for a panel (about a quarter second) instead of jumping.
        self._framing += (target - self._framing) * min(1.0, (now - self._last) * 10.0)
        self._last = now
        runner = self.runner
        pose = self.agent.pose(now - self._origin, runner.performance_time() if runner else 0.0)
        camera = FramedCamera(
            self.camera.eye,
            self.camera.target,
            self.camera.fov_y,
            shift=(AGENT_SHARE - 1.0) * self._framing,
        )
        self.window.draw_pose(pose, camera, now)
