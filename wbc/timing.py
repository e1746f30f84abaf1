"""Per-tick wall-clock timing (time.perf_counter) kept in a preallocated buffer."""

from __future__ import annotations

import numpy as np


class TickTimer:
    """Records durations (s) in a ring of ``window`` entries; summary in microseconds."""

    def __init__(self, window: int = 200_000):
        self._buf = np.zeros(int(window))
        self._n = 0

    def record(self, seconds: float) -> None:
        self._buf[self._n % len(self._buf)] = seconds
        self._n += 1

    def reset(self) -> None:
        self._n = 0

    @property
    def count(self) -> int:
        return self._n

    def mean_us(self) -> float:
        """Mean duration (us) over the recorded window (NaN when empty)."""
        k = min(self._n, len(self._buf))
        return float(np.mean(self._buf[:k]) * 1e6) if k else float("nan")

    def summary(self) -> dict:
        """{'n', 'median_us', 'p99_us', 'max_us'} over the recorded window (NaN when empty)."""
        k = min(self._n, len(self._buf))
        if k == 0:
            return {"n": 0, "median_us": float("nan"), "p99_us": float("nan"), "max_us": float("nan")}
        us = self._buf[:k] * 1e6
        return {"n": int(self._n), "median_us": float(np.median(us)),
                "p99_us": float(np.percentile(us, 99)), "max_us": float(np.max(us))}
