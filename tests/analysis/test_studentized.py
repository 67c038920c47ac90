"""The studentized range survival function against exact identities, scipy and R's ptukey."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest
from scipy import stats

from analysis import AnalysisError
from analysis.studentized import LARGE_DF, studentized_range_sf

Q = np.array([0.05, 0.3, 1.0, 2.0, 3.0, 3.6, 4.5, 6.0, 8.0, 12.0, 20.0])


@pytest.mark.parametrize("df", [1.5, 3.0, 7.0, 47.0, 999.0, 20_000.0])
def test_two_means_are_a_two_sided_t_test(df: float) -> None:
    # With k = 2, Q = |T|·√2 exactly: an identity independent of any quadrature.
    expected = 2.0 * stats.t.sf(Q / np.sqrt(2.0), df)
    np.testing.assert_allclose(studentized_range_sf(Q, 2, df), expected, rtol=0, atol=1e-11)


@pytest.mark.parametrize("k", [3, 4, 6])
@pytest.mark.parametrize("df", [3.0, 7.0, 23.0, 999.0, 9_999.0])
def test_equals_scipy(k: int, df: float) -> None:
    q = Q[[1, 3, 5, 7, 9]]
    expected = stats.studentized_range.sf(q, k, df)
    np.testing.assert_allclose(studentized_range_sf(q, k, df), expected, rtol=0, atol=1e-10)


def test_many_degrees_of_freedom_use_the_range_of_normals_as_r_does() -> None:
    # Above 25,000 df R's ptukey takes S = 1; so does scipy above 100,000.
    assert LARGE_DF == 25_000.0
    limit = stats.studentized_range.sf(Q, 4, 1e6)
    np.testing.assert_allclose(studentized_range_sf(Q, 4, 30_000.0), limit, rtol=0, atol=1e-10)
    below = studentized_range_sf(Q, 4, LARGE_DF)
    assert np.abs(below - limit).max() < 3e-5


@pytest.mark.skipif(shutil.which("Rscript") is None, reason="R (Rscript) is not installed")
def test_equals_r_ptukey() -> None:
    # R's ptukey is itself a fixed quadrature, accurate to ~1e-10 from 15 df on (at 3 df it is
    # 5e-5 off scipy and this function, which agree to 1e-14 there).
    cases = [(k, df) for k in (2, 4, 6) for df in (15.0, 47.0, 999.0, 29_997.0)]
    script = "q <- c({}); ".format(", ".join(map(repr, Q.tolist()))) + "; ".join(
        f"cat(format(ptukey(q, {k}, {df!r}, lower.tail = FALSE), digits = 17), '\\n')"
        for k, df in cases
    )
    done = subprocess.run(
        ["Rscript", "-e", script], capture_output=True, text=True, check=True, timeout=60
    )
    for (k, df), line in zip(cases, done.stdout.splitlines(), strict=True):
        expected = np.array([float(value) for value in line.split()])
        ours = studentized_range_sf(Q, k, df)
        np.testing.assert_allclose(ours, expected, rtol=0, atol=1e-9, err_msg=f"k={k} df={df}")


def test_edges_and_shapes() -> None:
    values = studentized_range_sf(np.array([[0.0, np.inf], [np.nan, -1.0]]), 4, 10.0)
    assert values.shape == (2, 2)
    assert values[0, 0] == 1.0
    assert values[0, 1] == 0.0
    assert np.isnan(values[1, 0])
    assert values[1, 1] == 1.0
    assert np.all(np.diff(studentized_range_sf(Q, 4, 10.0)) < 0)  # decreasing in q
    for df, k in ((0.0, 4), (np.inf, 4), (10.0, 1)):
        with pytest.raises(AnalysisError, match="studentized range"):
            studentized_range_sf(Q, k, df)
