"""What the report scripts share: the number formats of their tables, and writing a report.

The formats are the committed reports' own (a true minus sign, an en dash for a missing
value), so a script that uses them re-renders its report byte for byte.
"""
from __future__ import annotations

import math
from pathlib import Path

MINUS = "\u2212"
MISSING = "–"


def pct(fraction: float | None) -> str:
    """A relative offset given as a fraction, as ``+12.3 %`` / ``−4.5 %`` (``—`` when there is
    none or it is not finite)."""
    if fraction is None or not math.isfinite(fraction):
        return "—"
    return f"{100 * fraction:+.1f} %".replace("-", MINUS)


def fmt(value, spec: str = ".3g") -> str:
    """``value`` formatted by ``spec``; :data:`MISSING` for None or a non-finite float."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return MISSING
    return format(value, spec)


def publish(path: Path, text: str) -> str:
    """Write the report ``text`` to ``path`` and print it (what a render shows and keeps)."""
    path.write_text(text)
    print(text)
    return text
