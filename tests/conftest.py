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


@pytest.fixture
def agree_within_noise():
    """A check that the picture ``on`` equals ``off_1`` within the noise (``off_2``: another seed).

    Used by the shadow roulette's tests (plugins/whitted.py, plugins/hazy_path.py).
    """
    return _agree_within_noise


def _agree_within_noise(on, off_1, off_2):
    """4×8-pixel blocks within twice the seed-to-seed spread; the dim pixels (where the roulette
    acts; the glitter's mean alone moves 10 % from seed to seed at this size) within 1 %."""
    def blocks(image):
        h, w = image.shape[0] // 4 * 4, image.shape[1] // 8 * 8
        return image[:h, :w].reshape(h // 4, 4, w // 8, 8, 3).mean(axis=(1, 3))

    noise = np.sqrt(np.mean((blocks(off_1) - blocks(off_2)) ** 2))
    assert np.sqrt(np.mean((blocks(on) - blocks(off_1)) ** 2)) < 2.0 * noise
    dim = (off_1.mean(axis=-1) < 0.5) & (off_2.mean(axis=-1) < 0.5)
    assert dim.mean() > 0.5
    assert on[dim].mean() == pytest.approx(off_1[dim].mean(), rel=0.01)
