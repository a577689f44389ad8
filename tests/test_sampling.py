"""oceanboat.rendering.sampling: sample counts that Mitsuba's multijitter takes exactly."""

from __future__ import annotations

import pytest

from oceanboat.rendering import sampling


@pytest.mark.parametrize("spp", [1, 2, 3, 5, 7, 16, 32, 128, 131, 187, 1000, 4097, 65536])
def test_counts_are_exact_and_sum_to_spp(spp):
    counts = sampling.multijitter_counts(spp)
    assert sum(counts) == spp
    assert all(sampling.multijitter_exact(c) for c in counts)
    assert len(counts) <= 4 and counts == sorted(counts, reverse=True)


def test_two_passes_where_possible():
    assert sampling.multijitter_counts(16) == [16]
    assert sampling.multijitter_counts(128) == [120, 8]
    assert sampling.multijitter_counts(131) == [121, 9, 1]


def test_exactness_and_rounding_are_mitsubas(mi):
    """Against Mitsuba's own multijitter: the count it keeps for each request."""
    for spp in range(1, 300):
        sampler = mi.load_dict({"type": "multijitter", "sample_count": spp})
        assert sampler.sample_count() == sampling.multijitter_round_up(spp), spp
        assert sampling.multijitter_exact(spp) == (sampler.sample_count() == spp), spp
