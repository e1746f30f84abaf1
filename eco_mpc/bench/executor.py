"""Run bench cases in parallel: in-process (1 worker), a local process pool, or a Dask cluster.

Every case goes through :func:`call_safely`, so an exception in a case comes back as a failed result
carrying its reason instead of stopping the sweep; a worker that dies outright (its future raises)
is turned into a failed result the same way. Results are handed to ``on_result`` in the parent as each
case finishes, in completion order.

Pool workers are never forked from this process: a fork copies whatever threads and locks it holds
(torch's thread pool once a policy has been loaded, for one), and a forked worker can deadlock in
them. Workers start from a fork server (a fresh interpreter that has imported the bench modules but
never torch) where the platform has one, else by spawn; Dask starts its workers by spawn.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import traceback
import uuid
from concurrent.futures import ProcessPoolExecutor, as_completed

BACKENDS = ("local", "dask")


def failure(case, reason: str) -> dict:
    return {"failed": True, "reason": reason, "case": case}


def call_safely(task, case):
    """``task(case)``, or a failure record with the exception's type, message and last frame."""
    try:
        return task(case)
    except Exception as exc:  # noqa: BLE001 - any case error is a result, not a crash of the sweep
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" (at {os.path.basename(tb[-1].filename)}:{tb[-1].lineno})" if tb else ""
        return failure(case, f"{type(exc).__name__}: {exc}{where}")


#: imported once by the fork server, so that each worker starts with the bench (not torch) loaded
FORKSERVER_PRELOAD = ["numpy", "mujoco", "eco_mpc.runner", "eco_mpc.bench.energy_bench", "eco_mpc.bench.push_sweep",
                      "eco_mpc.bench.faults"]


def pool_context():
    """The start method of the local pool: 'forkserver' where available, else 'spawn' (never 'fork')."""
    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(FORKSERVER_PRELOAD)
        return ctx
    return mp.get_context("spawn")


def import_dask():
    try:
        from dask.distributed import Client, LocalCluster, as_completed as dask_as_completed
    except ImportError as exc:
        raise ImportError("the Dask back end needs dask[distributed]: pip install 'eco-mpc[dist]'") from exc
    return Client, LocalCluster, dask_as_completed


def run_cases(task, cases, on_result, workers: int = 1, backend: str = "local",
              scheduler: str | None = None) -> None:
    """Run ``task`` on every case; call ``on_result(case, result)`` in this process as each finishes.

    workers: processes for the local pool (1 runs in this process); for Dask without a scheduler,
        the LocalCluster's worker count. scheduler: address of a running Dask scheduler
        (e.g. tcp://127.0.0.1:8786); without it a LocalCluster on 127.0.0.1 is started and closed.
    """
    if backend not in BACKENDS:
        raise ValueError(f"backend {backend!r} is not one of {BACKENDS}")
    if workers < 1:
        raise ValueError(f"workers={workers} must be >= 1")
    if scheduler and backend != "dask":
        raise ValueError("--scheduler needs --backend dask")
    cases = list(cases)
    if not cases:
        return
    if backend == "dask":
        _run_dask(task, cases, on_result, workers, scheduler)
    elif workers == 1:
        for case in cases:
            on_result(case, call_safely(task, case))
    else:
        pool = ProcessPoolExecutor(max_workers=min(workers, len(cases)), mp_context=pool_context())
        try:
            futures = {pool.submit(call_safely, task, c): c for c in cases}
            for fut in as_completed(futures):
                case = futures[fut]
                try:
                    result = fut.result()
                except Exception as exc:  # noqa: BLE001 - a dead worker fails its case only
                    result = failure(case, f"worker error: {type(exc).__name__}: {exc}")
                on_result(case, result)
        except BaseException:
            # interrupted (Ctrl-C) or on_result failed: drop the queued cases instead of running them
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True)


def _run_dask(task, cases, on_result, workers: int, scheduler: str | None) -> None:
    Client, LocalCluster, dask_as_completed = import_dask()
    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, host="127.0.0.1",
                               dashboard_address=None, processes=True)
        client = Client(cluster)
    try:
        futures = {}
        token = uuid.uuid4().hex[:8]  # keys stay unique when several sweeps share one scheduler
        for c in cases:
            fut = client.submit(call_safely, task, c, pure=False, key=f"bench-{c.id}-{token}")
            futures[fut.key] = (fut, c)
        for fut in dask_as_completed([f for f, _ in futures.values()]):
            case = futures[fut.key][1]
            try:
                result = fut.result()
            except Exception as exc:  # noqa: BLE001 - a lost worker fails its case only
                result = failure(case, f"worker error: {type(exc).__name__}: {exc}")
            on_result(case, result)
            fut.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
