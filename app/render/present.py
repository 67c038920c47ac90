"""Showing only the changed part of a glfw window's frame: ``glXCopySubBufferMESA``.

A swap hands the whole back buffer to the display (under Xvfb, a copy of every pixel) and
leaves the back buffer undefined, so the next frame must be drawn whole. Mesa's
``GLX_MESA_copy_sub_buffer`` copies a rectangle of the back buffer to the window and leaves the
back buffer as it was: a frame then redraws and copies only the rectangle that changed
(:mod:`app.render.damage`). It does not wait for the display's refresh, so a window that asked
for vsync uses it only where the display cannot wait for one anyway (no swap control: Mesa's
software GLX, as under Xvfb).
"""

from __future__ import annotations

import ctypes
from typing import Any

from app.render.damage import PixelRect

_SWAP_CONTROL = ("GLX_EXT_swap_control", "GLX_MESA_swap_control", "GLX_SGI_swap_control")


class SubBufferCopy:
    """``glXCopySubBufferMESA`` bound to one glfw window (see :meth:`find`)."""

    def __init__(self, copy: Any, display: int, drawable: int) -> None:
        self._copy, self._display, self._drawable = copy, display, drawable

    @classmethod
    def find(cls, handle: Any, *, vsync: bool) -> SubBufferCopy | None:
        """The copy for glfw window ``handle``, or None where the display has none (not GLX,
        no extension) or could wait for the refresh the window asked for with ``vsync``."""
        import glfw

        try:
            display, drawable = glfw.get_x11_display(), glfw.get_glx_window(handle)
            library, xlib = ctypes.CDLL("libGL.so.1"), ctypes.CDLL("libX11.so.6")
        except (AttributeError, OSError, glfw.GLFWError):  # not X11, or no libGL
            return None
        if not display or not drawable:
            return None
        xlib.XDefaultScreen.restype, xlib.XDefaultScreen.argtypes = ctypes.c_int, [ctypes.c_void_p]
        query = library.glXQueryExtensionsString
        query.restype, query.argtypes = ctypes.c_char_p, [ctypes.c_void_p, ctypes.c_int]
        screen = xlib.XDefaultScreen(ctypes.c_void_p(display))
        names = query(ctypes.c_void_p(display), screen) or b""
        extensions = set(names.decode(errors="replace").split())
        if "GLX_MESA_copy_sub_buffer" not in extensions:
            return None
        if vsync and extensions.intersection(_SWAP_CONTROL):
            return None
        address = library.glXGetProcAddressARB
        address.restype, address.argtypes = ctypes.c_void_p, [ctypes.c_char_p]
        pointer = address(b"glXCopySubBufferMESA")
        if not pointer:
            return None
        signature = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_ulong, *(ctypes.c_int,) * 4)
        return cls(signature(pointer), display, drawable)

    def __call__(self, rect: PixelRect) -> None:
        """Show ``rect`` of the back buffer in the window (nothing for an empty one)."""
        if not rect.empty:
            self._copy(ctypes.c_void_p(self._display), self._drawable, *rect.scissor)
