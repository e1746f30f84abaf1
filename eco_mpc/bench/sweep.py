"""The journalled sweep loop the benches share: skip the cases already recorded, run the rest through
:func:`eco_mpc.bench.executor.run_cases`, turn each result into a row in this process, journal it
(:class:`eco_mpc.bench.results.ResultStore`) and count it on the progress bar."""

from __future__ import annotations

from eco_mpc.bench.executor import run_cases
from eco_mpc.bench.progress import Progress
from eco_mpc.bench.results import ResultStore


def run_journalled(task, cases, store: ResultStore, to_row, label: str, retry_failed: bool = False,
                   progress: bool = True, workers: int = 1, backend: str = "local",
                   scheduler: str | None = None) -> None:
    """Run ``task`` on the cases ``store`` has not recorded (or recorded as failed, with
    ``retry_failed``); ``to_row(case, result)`` makes the row to record (``result`` may be the
    executor's failure record) and may write files beside it."""
    todo = [c for c in cases if not store.done(c.id, retry_failed)]
    bar = Progress(len(cases), len(cases) - len(todo), label, enabled=progress)

    def on_result(case, result) -> None:
        row = to_row(case, result)
        store.add(row)
        bar.update(row["status"] != "ok")

    try:
        run_cases(task, todo, on_result, workers=workers, backend=backend, scheduler=scheduler)
    finally:
        bar.close()
    store.write_csv()
