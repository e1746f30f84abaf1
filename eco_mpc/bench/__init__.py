"""Benchmarks and sweeps over any controller that speaks the controller protocol.

- :mod:`eco_mpc.bench.energy_bench`: controllers x speed commands x seeded runs, metered after a settle
  period; energy.csv, a Table IV style energy.md and overlaid trajectory plots.
- :mod:`eco_mpc.bench.push_sweep`: force pulses on the pelvis from several directions, durations and
  gait timings; per case a bisection on the magnitude for the largest push survived, held against the
  LIP capturability bound of :mod:`eco_mpc.bench.lip_bound`.

Cases run in a local process pool or on a Dask cluster (:mod:`eco_mpc.bench.executor`); each result is
journalled as it arrives (:mod:`eco_mpc.bench.results`), so a killed sweep resumes where it stopped.
"""
