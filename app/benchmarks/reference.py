"""Fixed reference workloads and the machine description behind ``laughlab bench``.

Two machines' figures compare through their references, measured in the same run:

- ``ref_cpu_ms``: median time of a fixed numpy kernel (float64 matmul and einsum on 160×160
  matrices, one BLAS thread), the reference of every compute key except rendering;
- ``ref_gl_fill_ms``: median time of ten fixed full-screen fills at 1280×720 (a fragment shader
  with a short arithmetic loop) in the render benchmark's EGL context, the reference of the
  rendering keys (``render_*``, ``window_fps*``).

Each figure is also given as ``<key>_per_ref``: a time key (unit ``_s``, ``_ms`` or ``_us`` in its
name) converted to milliseconds and divided by its reference's milliseconds (how many reference
workloads it lasts); a rate key (``*_factor*``, ``*fps*``, per second) multiplied by its
reference's seconds (how much it does per reference workload). Keys that measure simulated or
audio time rather than compute (``trigger_latency_*``, ``reaction_latency_*``) have none.
"""

from __future__ import annotations

import math
import os
import platform
import statistics
import subprocess
import time
from pathlib import Path
from typing import Any

import numpy as np

CPU_REFERENCE = "ref_cpu_ms"
GL_REFERENCE = "ref_gl_fill_ms"
REFERENCES = (CPU_REFERENCE, GL_REFERENCE)
NOT_COMPUTE = ("trigger_latency_", "reaction_latency_")
GL_KEYS = ("render_", "window_fps")
CPU_KERNEL_SIZE = 160
CPU_KERNEL_LOOPS = 40
GL_FILL_SIZE = (1280, 720)
GL_FILLS = 10

GL_FILL_VERTEX = """
#version 330
in vec2 position;
out vec2 uv;
void main() {
    uv = position * 0.5 + 0.5;
    gl_Position = vec4(position, 0.0, 1.0);
}
"""

GL_FILL_FRAGMENT = """
#version 330
in vec2 uv;
uniform float phase;
out vec4 color;
void main() {
    vec3 c = vec3(uv, phase);
    for (int i = 0; i < 8; ++i) {
        c = fract(c * 1.618 + vec3(0.31, 0.17, 0.07) * dot(c, vec3(0.5, 0.3, 0.2)));
    }
    color = vec4(c, 1.0);
}
"""


def cpu_model() -> str:
    """The CPU's model name from ``/proc/cpuinfo`` (``lscpu`` where that has none)."""
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8").splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    try:
        done = subprocess.run(
            ["lscpu"], capture_output=True, text=True, timeout=10, check=False, env={"LC_ALL": "C"}
        )
        for line in done.stdout.splitlines():
            if line.startswith("Model name:"):
                return line.split(":", 1)[1].strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return platform.processor() or platform.machine()


def usable_cores() -> int:
    """Cores this process may run on (its affinity), else the machine's count."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def load_average() -> list[float]:
    """The 1, 5 and 15 minute load averages (NaN where the platform has none)."""
    try:
        return [round(value, 2) for value in os.getloadavg()]
    except OSError:
        return [math.nan] * 3


def cpu_kernel() -> float:
    """The fixed numpy kernel once; returns its checksum (so nothing is optimised away)."""
    rng = np.random.default_rng(16)
    a = rng.standard_normal((CPU_KERNEL_SIZE, CPU_KERNEL_SIZE)) / CPU_KERNEL_SIZE
    b = rng.standard_normal((CPU_KERNEL_SIZE, CPU_KERNEL_SIZE)) / CPU_KERNEL_SIZE
    total = 0.0
    for _ in range(CPU_KERNEL_LOOPS):
        c = a @ b + np.eye(CPU_KERNEL_SIZE)
        d = np.einsum("ij,jk->ik", c, a)
        total += float(np.einsum("ii", d)) + float(np.tanh(c).sum())
    return total


def cpu_reference_times(repeats: int) -> list[float]:
    """Milliseconds of :func:`cpu_kernel`, ``repeats`` times, BLAS limited to one thread."""
    from threadpoolctl import threadpool_limits

    times = []
    with threadpool_limits(limits=1):
        cpu_kernel()  # warm
        for _ in range(repeats):
            started = time.perf_counter()
            cpu_kernel()
            times.append((time.perf_counter() - started) * 1000.0)
    return times


def gl_fill_times(ctx: Any, repeats: int) -> list[float]:
    """Milliseconds of :data:`GL_FILLS` full-screen fills at :data:`GL_FILL_SIZE` in ``ctx``,
    ``repeats`` times (each finished and one pixel read back)."""
    program = ctx.program(vertex_shader=GL_FILL_VERTEX, fragment_shader=GL_FILL_FRAGMENT)
    triangle = ctx.buffer(np.array([-1.0, -1.0, 3.0, -1.0, -1.0, 3.0], dtype="f4").tobytes())
    vao = ctx.vertex_array(program, [(triangle, "2f", "position")])
    color = ctx.renderbuffer(GL_FILL_SIZE, 4)
    target = ctx.framebuffer([color])
    saved_viewport = ctx.viewport
    times = []
    try:
        target.use()
        ctx.viewport = (0, 0, *GL_FILL_SIZE)
        for repeat in range(repeats + 2):
            started = time.perf_counter()
            for fill in range(GL_FILLS):
                program["phase"].value = (repeat * GL_FILLS + fill) / 97.0
                vao.render()
            ctx.finish()
            target.read(viewport=(0, 0, 1, 1))
            times.append((time.perf_counter() - started) * 1000.0)
    finally:
        ctx.viewport = saved_viewport
        for resource in (vao, target, color, triangle, program):
            resource.release()
    return times[2:]


def gl_renderer(ctx: Any) -> str:
    return str(ctx.info.get("GL_RENDERER", "unknown"))


def standalone_gl(repeats: int) -> tuple[str | None, list[float]]:
    """The GL renderer string and :func:`gl_fill_times` in a fresh headless context (for a run
    without the render area); ``(None, [])`` where no EGL context can be made."""
    try:
        from app.render.offscreen import create_headless_context

        ctx = create_headless_context()
    except Exception:  # no GL on this machine: the figures say so
        return None, []
    try:
        return gl_renderer(ctx), gl_fill_times(ctx, repeats)
    finally:
        ctx.release()


def reference_of(key: str) -> str | None:
    """The reference key ``key`` is measured against, or None."""
    if key in REFERENCES or key.startswith(NOT_COMPUTE):
        return None
    return GL_REFERENCE if key.startswith(GL_KEYS) else CPU_REFERENCE


def per_ref(key: str, value: float, reference_ms: float) -> float | None:
    """``key``'s figure relative to its reference (see the module's docstring), or None for a
    key that is neither a time nor a rate."""
    words = key.split("_")
    if "factor" in words or any("fps" in word for word in words):
        return value * reference_ms / 1000.0
    for unit, scale in (("us", 1e-3), ("ms", 1.0), ("s", 1000.0)):
        if unit in words:
            return value * scale / reference_ms
    return None


def add_per_ref(results: dict[str, Any]) -> dict[str, float]:
    """``<key>_per_ref`` for every key of ``results`` with a measured reference."""
    ratios: dict[str, float] = {}
    for key, value in results.items():
        reference = reference_of(key)
        if reference is None or not isinstance(value, (int, float)):
            continue
        reference_ms = results.get(reference)
        if not isinstance(reference_ms, float) or not math.isfinite(reference_ms):
            continue
        ratio = per_ref(key, float(value), reference_ms)
        if ratio is not None:
            ratios[f"{key}_per_ref"] = ratio
    return ratios


def median(values: list[float]) -> float:
    return statistics.median(values) if values else math.nan
