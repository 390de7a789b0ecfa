"""Where batches of candidates run: local processes (loky, joblib's executor) or a Dask
distributed cluster. Both give each batch's results as it completes; a batch whose worker dies
is run again. On a Dask cluster that is the only batch lost; local processes (loky) are all
restarted when one dies, so the batches the other workers were running are run again too.

A batch is ``(problem, [(key, x), ...])``; its result ``[(key, objectives, constraints,
status), ...]``. The worker's function, :func:`evaluate_batch`, is this module's, so every worker
imports the same code; the model's caches (the fin's template tree, the servo specs, the shared
solids) live in the worker process and are built once per worker.
"""

from __future__ import annotations

import asyncio
import os
import time
import uuid
from typing import Iterable, Iterator

from ..errors import FinValueError

#: Times a batch is submitted again after its worker died.
RETRIES = 3


def evaluate_batch(problem, items):
    """Evaluate ``items`` [(key, x)] of ``problem`` in this process."""
    out = []
    for key, x in items:
        F, G, status = problem.evaluate(x)
        out.append((key, F, G, status))
    return out


def evaluate_batch_into(problem, items, queue: str, index: int) -> None:
    """Evaluate ``items`` on a Dask worker and put ``[index, result]`` on the scheduler's queue
    ``queue`` (the result then outlives the worker)."""
    from distributed import Queue
    result = evaluate_batch(problem, items)
    Queue(queue).put([index, [[list(key), list(F), list(G), status]
                              for key, F, G, status in result]])


def warm_worker() -> None:
    """Import the model's code and evaluate the packaged fin once in this worker (the template
    tree, the servo specs, the shared solids, the dynamics' modules), so that its first batch
    costs what the others do."""
    from . import candidate
    from .space import PAPER_GAIT
    candidate.evaluate({}, PAPER_GAIT, 32)


def local_worker() -> None:
    """A local worker's start: it leaves Ctrl-C to the search (which ends the workers, so that
    one line is all a Ctrl-C prints), then warms (:func:`warm_worker`)."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    warm_worker()


def _pause(seconds: float) -> int:
    time.sleep(seconds)
    return os.getpid()


class InProcess:
    """Batches evaluated one after the other in this process (``--workers 1``)."""

    workers = 1

    def run(self, problem, batches: list) -> Iterator[list]:
        for batch in batches:
            yield evaluate_batch(problem, batch)

    def close(self) -> None:
        pass


class LocalProcesses:
    """``workers`` local processes (loky's reusable executor)."""

    def __init__(self, workers: int):
        from joblib.externals.loky import get_reusable_executor
        self.workers = workers
        self._get = lambda: get_reusable_executor(max_workers=workers, timeout=300,
                                                  initializer=local_worker)
        self.restarts = 0

    def warm(self, seconds: float = 1.0) -> int:
        """Wait until every worker has started (and warmed): the number of distinct ones seen."""
        executor = self._get()
        pids = set()
        for _ in range(5):
            pids |= {f.result() for f in [executor.submit(_pause, seconds)
                                          for _ in range(self.workers)]}
            if len(pids) >= self.workers:
                break
        return len(pids)

    def run(self, problem, batches: list) -> Iterator[list]:
        from concurrent.futures import as_completed
        from joblib.externals.loky.process_executor import BrokenProcessPool
        todo = dict(enumerate(batches))
        for attempt in range(RETRIES + 1):
            executor = self._get()
            futures = {executor.submit(evaluate_batch, problem, b): i for i, b in todo.items()}
            broken = False
            try:
                for fut in as_completed(futures):
                    try:
                        result = fut.result()
                    except BrokenProcessPool:
                        broken = True
                        continue
                    del todo[futures[fut]]
                    yield result
            except BaseException:  # Ctrl-C, or the search stopped early: no batch goes on
                executor.shutdown(wait=True, kill_workers=True)
                raise
            if not broken or not todo:
                return
            self.restarts += 1
        raise FinValueError(f"{len(todo)} batch(es) failed {RETRIES + 1} times: their workers "
                            f"died")

    def close(self) -> None:
        pass


class DaskCluster:
    """A Dask distributed cluster at ``address`` (tcp://HOST:PORT), or a ``Client``."""

    def __init__(self, address, timeout: float = 10.0):
        from distributed import Client
        if isinstance(address, Client):
            self.client, self._own = address, False
        else:
            try:
                self.client = Client(address, timeout=timeout, set_as_default=False)
            except (OSError, TimeoutError) as e:
                raise FinValueError(f"--scheduler {address}: no Dask scheduler answers there "
                                    f"({type(e).__name__})") from None
            self._own = True
        self.workers = max(1, len(self.client.scheduler_info().get("workers", {})))
        self.client.run(warm_worker)

    def run(self, problem, batches: list) -> Iterator[list]:
        """Each batch's result as it arrives. A task puts its result on a queue held by the
        scheduler before it ends, so a worker that dies loses only the batch it was running
        (results kept in a worker's memory would die with it, and be computed again)."""
        from distributed import Queue
        name = f"fin-search-{uuid.uuid4().hex}"
        queue = Queue(name, client=self.client)
        futures = {i: self.client.submit(evaluate_batch_into, problem, b, name, i, pure=False,
                                         retries=RETRIES)
                   for i, b in enumerate(batches)}
        try:
            while futures:
                try:
                    index, result = queue.get(timeout=0.5)
                except (TimeoutError, asyncio.TimeoutError):
                    for fut in futures.values():
                        if fut.status == "error":
                            raise FinValueError(f"a batch failed on the cluster: "
                                                f"{fut.exception()!r}") from None
                    continue
                fut = futures.pop(index, None)
                if fut is None:
                    continue  # a batch whose worker died after putting its result: run twice
                fut.release()
                yield [(tuple(key), F, G, status) for key, F, G, status in result]
        finally:
            for fut in futures.values():
                fut.release()

    def close(self) -> None:
        if self._own:
            self.client.close()


def backend(workers: int, scheduler=None, *, in_process: bool | None = None):
    """The backend for ``--workers`` and ``--scheduler``."""
    if scheduler is not None:
        return DaskCluster(scheduler)
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= 1024:
        raise FinValueError(f"--workers = {workers!r} must be an integer in [1, 1024]")
    if in_process is None:
        in_process = workers == 1
    return InProcess() if in_process else LocalProcesses(workers)


def batched(items: list, size: int) -> list[list]:
    return [items[i:i + size] for i in range(0, len(items), size)]


def wait_for_workers(client, n: int, timeout: float = 60.0) -> None:
    """Wait until ``client``'s cluster has ``n`` workers."""
    t0 = time.monotonic()
    while len(client.scheduler_info().get("workers", {})) < n:
        if time.monotonic() - t0 > timeout:
            raise FinValueError(f"the cluster has no {n} workers after {timeout:g} s")
        time.sleep(0.1)


__all__ = ["InProcess", "LocalProcesses", "DaskCluster", "backend", "batched",
           "evaluate_batch", "evaluate_batch_into", "wait_for_workers", "Iterable"]
