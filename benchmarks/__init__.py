"""Scripts that print performance figures (run from the repository root as ``python -m benchmarks.NAME``).
Nothing here is asserted in tests: timing targets are read from these printouts."""
