"""Shared fixtures: a seeded random generator and a temporary working folder."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20140505)
