"""Progress bars (tqdm) on stderr, shown only on a terminal: a log file or a pipe gets no noise."""

from __future__ import annotations

import sys


def progress_bar(total: int, *, unit: str, desc: str, enabled: bool | None = None, initial: int = 0):
    """A tqdm bar over ``total`` steps of ``unit``, labelled ``desc``.

    ``enabled``: ``None`` shows it only when stderr is a terminal, ``False``
    never, ``True`` when stderr is a terminal too (never into a file or pipe).
    """
    from tqdm import tqdm  # here: importing tqdm costs more than a short render's bar is worth

    shown = sys.stderr.isatty() and (enabled is None or enabled)
    return tqdm(total=total, initial=initial, unit=unit, file=sys.stderr, disable=not shown,
                dynamic_ncols=True, desc=desc, leave=False)
