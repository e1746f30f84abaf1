"""The tick timer's ring buffer and summaries, by hand."""

import numpy as np
import pytest


def test_tick_timer_summary_and_mean_by_hand():
    from wbc.timing import TickTimer

    timer = TickTimer(window=4)
    assert timer.count == 0 and np.isnan(timer.mean_us()) and np.isnan(timer.summary()["median_us"])
    for s in (1e-6, 2e-6, 3e-6):
        timer.record(s)
    assert timer.mean_us() == pytest.approx(2.0)
    assert timer.summary()["median_us"] == pytest.approx(2.0)
    # the ring keeps the last 4: 3, 10, 20 and 2 us once 1 us is overwritten
    for s in (10e-6, 20e-6):
        timer.record(s)
    assert timer.count == 5 and timer.mean_us() == pytest.approx((20 + 2 + 3 + 10) / 4)
