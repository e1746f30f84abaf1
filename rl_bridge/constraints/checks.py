"""Range checks for config dataclasses: each raises ValueError naming the field and the range."""

from __future__ import annotations

import math
from collections.abc import Iterable


def check_range(name: str, value: float, low: float | None = None, high: float | None = None,
                low_open: bool = False, high_open: bool = False) -> None:
    """Raise ValueError unless ``value`` is finite and inside the stated interval."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    ok_low = low is None or (value > low if low_open else value >= low)
    ok_high = high is None or (value < high if high_open else value <= high)
    if not (ok_low and ok_high):
        lo = "-inf" if low is None else f"{low}"
        hi = "inf" if high is None else f"{high}"
        raise ValueError(f"{name} must be in {'(' if low_open else '['}{lo}, {hi}{')' if high_open else ']'}"
                         f", got {value!r}")


def check_choice(name: str, value: str, choices: Iterable[str]) -> None:
    choices = tuple(choices)
    if value not in choices:
        raise ValueError(f"{name} must be one of {choices}, got {value!r}")


def broadcast(name: str, value: float | Iterable[float], n: int) -> tuple[float, ...]:
    """A scalar repeated ``n`` times, or a sequence that must have length ``n``."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return (float(value),) * n
    values = tuple(float(v) for v in value)
    if len(values) != n:
        raise ValueError(f"{name} needs {n} values (one per constraint), got {len(values)}")
    return values
