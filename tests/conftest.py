"""Shared fixtures: the Mitsuba variant is set once per session, RNGs are seeded."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="session")
def mi():
    """Mitsuba with ``llvm_ad_rgb`` set and oceanboat's plugins registered."""
    from oceanboat.rendering.runtime import load_mitsuba

    return load_mitsuba("llvm_ad_rgb")


@pytest.fixture
def rng():
    """A seeded numpy random generator (never the global one)."""
    return np.random.default_rng(20261213)


def pytest_addoption(parser):
    parser.addoption("--regenerate-references", action="store_true", default=False,
                     help="write the reference renders of tests/test_references.py anew")
