"""The benchmarks' common ending: their report as JSON, into ``--out`` or onto stdout."""

from __future__ import annotations

import json
import sys
from pathlib import Path


def emit(report: dict, out: str | None) -> int:
    """Write ``report`` as indented JSON to the file ``out``, or to stdout without one; return 0."""
    text = json.dumps(report, indent=1)
    if out:
        Path(out).write_text(text + "\n", encoding="utf-8")
    else:
        sys.stdout.write(text + "\n")
    return 0
