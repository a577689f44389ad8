"""Sample counts that Mitsuba's ``multijitter`` sampler takes as they are.

``render.sampler = "jittered"`` (and ``"regular"``) use ``multijitter``, which
stratifies n samples on a grid of ⌊√n⌋ × ⌈n/⌊√n⌋⌉ cells and silently renders
more samples for any other n (32 became 35, 128 became 132, with a warning
in red). oceanboat renders such counts as a few passes of exact counts
instead, so a picture has exactly the samples asked for.
"""

from __future__ import annotations

import math


def multijitter_exact(count: int) -> bool:
    """True if ``multijitter`` takes ``count`` ≥ 1 samples as they are (no rounding up)."""
    return count % math.isqrt(count) == 0


def multijitter_counts(spp: int) -> list[int]:
    """Split ``spp`` ≥ 1 into passes that ``multijitter`` takes exactly (few, largest first).

    One pass when ``spp`` is exact, else two when possible (128 = 120 + 8),
    else the largest exact count first, repeatedly (131 = 121 + 9 + 1).
    """
    if multijitter_exact(spp):
        return [spp]
    for first in range(spp - 1, spp // 2 - 1, -1):
        if multijitter_exact(first) and multijitter_exact(spp - first):
            return [first, spp - first]
    counts = []
    while spp:
        k = math.isqrt(spp)
        first = max(c for c in (k * k, k * k + k, k * k + 2 * k) if c <= spp)
        counts.append(first)
        spp -= first
    return counts


def multijitter_round_up(spp: int) -> int:
    """The count ``multijitter`` renders when asked for ``spp`` ≥ 1: ⌊√n⌋·⌈n/⌊√n⌋⌉."""
    k = math.isqrt(spp)
    return k * -(-spp // k)
