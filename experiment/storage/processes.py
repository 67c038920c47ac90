"""Which process and computer this is: the computer's boot and a token of a running process
that changes when its id is reused, so that a lease (or a half-made database file) left by a
crashed program is recognised as such."""

from __future__ import annotations

import os
from pathlib import Path

# --- which process holds a lease ---------------------------------------------------------------

_PROC = Path("/proc/self/stat").exists()


def _boot_id() -> str:
    try:
        return Path("/proc/sys/kernel/random/boot_id").read_text(encoding="ascii").strip()
    except OSError:
        return ""


def _process_start(pid: int) -> str | None:
    """A token of the running process ``pid`` that changes when the pid is reused; None when
    no such process runs (a zombie counts as gone)."""
    if _PROC:
        try:
            text = Path(f"/proc/{pid}/stat").read_text(encoding="ascii", errors="replace")
        except OSError:
            return None
        fields = text[text.rfind(")") + 2 :].split()
        if not fields or fields[0] in ("Z", "X", "x"):
            return None
        return fields[19] if len(fields) > 19 else ""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return None
    except PermissionError:
        pass
    return ""
