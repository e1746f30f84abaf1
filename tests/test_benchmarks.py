"""The benchmark scripts run end to end on short settings and print their figures.

They are not part of the package, so nothing else imports them: a change to the bench (a controller
that now reads the sensors, a planner statistic that is empty on a short run) would break them
silently. Each case runs one script's ``main`` with a few ticks and checks the lines it must print.
"""

from __future__ import annotations

import importlib

import pytest

CASES = [
    ("wbc_qp", ["--ticks", "30", "--solvers", "daqp"], ["double stance daqp", "single stance daqp"]),
    ("planner_qp", ["--solves", "20", "--solvers", "daqp"], ["planner.solve (daqp", "plan_offline"]),
    ("walker_loop", ["--duration", "0.5"], ["real-time factor per CPU second", "per tick"]),
    ("daqp_update", ["--duration", "0.3", "--repeats", "1"], ["update + solve"]),
    ("student_acceptance", ["bc", "--table-ii", "--seconds", "0.3", "--seeds", "0,1"],
     ["Table II randomization at scale 1", "0.15 m/s seed 1:", "in 2 / 2 runs (needs 90%): PASS"]),
]


@pytest.mark.parametrize("module, argv, expected", CASES, ids=[c[0] for c in CASES])
def test_a_benchmark_runs_on_short_settings(module, argv, expected, capsys):
    importlib.import_module(f"benchmarks.{module}").main(argv)
    out = capsys.readouterr().out
    for line in expected:
        assert line in out, f"benchmarks.{module} did not print {line!r}:\n{out}"


@pytest.mark.parametrize("module, argv, message", [
    ("planner_qp", ["--solves", "0"], "--solves must be at least 1"),
    ("wbc_qp", ["--ticks", "0"], "--ticks must be at least 1"),
    ("student_acceptance", ["bc", "--randomization-scale", "0.5"], "--randomization-scale needs --table-ii"),
    ("student_acceptance", ["bc", "--table-ii", "--randomization-scale", "2"], "randomization_scale=2.0 is outside"),
])
def test_a_benchmark_refuses_a_bad_setting(module, argv, message, capsys):
    with pytest.raises(SystemExit):
        importlib.import_module(f"benchmarks.{module}").main(argv)
    assert message in capsys.readouterr().err
