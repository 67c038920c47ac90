"""The machine-aware fields of ``laughlab bench --json``: machine description, reference
workloads, ``<key>_per_ref`` and repetitions."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from app.benchmarks import reference


def test_the_reference_workloads_are_finite_and_positive() -> None:
    cpu = reference.cpu_reference_times(2)
    name, fills = reference.standalone_gl(2)
    assert len(cpu) == 2
    assert all(math.isfinite(t) and t > 0 for t in cpu)
    assert name
    assert isinstance(name, str)
    assert len(fills) == 2
    assert all(math.isfinite(t) and t > 0 for t in fills)


def test_per_ref_divides_times_and_multiplies_rates() -> None:
    results = {
        reference.CPU_REFERENCE: 50.0,
        reference.GL_REFERENCE: 10.0,
        "train_s": 2.0,
        "synth_first_frame_ms": 5.0,
        "stream_frame_us_p99": 200.0,
        "synth_realtime_factor": 400.0,
        "render_frame_ms_median": 20.0,
        "window_fps": 30.0,
        "trigger_latency_ms_median": 300.0,
    }
    ratios = reference.add_per_ref(results)
    assert ratios == pytest.approx(
        {
            "train_s_per_ref": 2000.0 / 50.0,
            "synth_first_frame_ms_per_ref": 5.0 / 50.0,
            "stream_frame_us_p99_per_ref": 0.2 / 50.0,
            "synth_realtime_factor_per_ref": 400.0 * 0.05,
            "render_frame_ms_median_per_ref": 20.0 / 10.0,
            "window_fps_per_ref": 30.0 * 0.01,
        }
    )
    del results[reference.GL_REFERENCE]
    assert "render_frame_ms_median_per_ref" not in reference.add_per_ref(results)


@pytest.mark.slow
def test_bench_json_reports_the_machine_references_and_ratios() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "app.cli", "bench", "--json", "--quick", "--only", "corpus"],
        capture_output=True,
        text=True,
        timeout=300,
        check=True,
    )
    figures = json.loads(done.stdout)
    machine = figures["machine"]
    for key in ("platform", "processor", "cpus", "python"):  # the keys scripts rely on
        assert key in machine
    assert machine["cpu_model"]
    assert machine["cores"] >= 1
    assert machine["gl_renderer"]
    for load in ("load_before", "load_after"):
        assert len(machine[load]) == 3
        assert all(math.isfinite(v) for v in machine[load])
    ref = figures[reference.CPU_REFERENCE]
    assert math.isfinite(ref)
    assert ref > 0
    for key in ("corpus_build_s", "train_s"):
        assert math.isfinite(figures[key])
        assert figures[key] > 0
        assert figures[f"{key}_per_ref"] == pytest.approx(figures[key] * 1000.0 / ref)
        assert figures["repetitions"][key] == 1
    assert figures["repetitions"][reference.CPU_REFERENCE] == 6
