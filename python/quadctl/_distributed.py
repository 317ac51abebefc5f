"""The chunks of a distributed Monte Carlo batch (``quadctl.monte_carlo(..., executor=...)``).

``monte_carlo`` (in Rust) validates the batch, then calls :func:`run_chunks` here: the runs
``0..runs`` are cut into chunks of ``chunk_size`` consecutive runs, each chunk is one task
:func:`_run_chunk` on the executor (a ``dask.distributed.Client`` or any
``concurrent.futures.Executor``), which runs it single-threaded in its worker through
``MonteCarloConfig._run_range`` (the Rust ``run_range``, the GIL released) and returns its runs
as bytes. The bytes come back in run order and Rust summarises them
(``McSummary::from_runs``), so the numbers are bit-identical to the in-process batch.

Dask is optional: a client is recognised by its class (``distributed.client.Client`` or a
subclass) without importing dask, so this module works where dask is not installed.
"""

from __future__ import annotations

import concurrent.futures
import importlib
import operator
import os
import sys
from collections.abc import Callable, Iterable
from typing import Any

from quadctl import _core

#: Chunks per worker when ``chunk_size`` is not given: enough for the load to even out when a
#: worker is slow, few enough that the per-task overhead stays small.
CHUNKS_PER_WORKER = 4

_VALID_EXECUTORS = "None, a dask.distributed.Client or a concurrent.futures.Executor"


def _run_chunk(config: _core.MonteCarloConfig, start: int, end: int) -> bytes:
    """The runs ``start..end`` of ``config`` on the worker's calling thread, as bytes.

    A module-level function, so that pickle sends it by reference (``quadctl._distributed._run_chunk``).
    """
    return config._run_range(start, end)


def is_dask_client(obj: object) -> bool:
    """True if ``obj`` is a ``dask.distributed.Client`` (checked by class, dask not imported)."""
    return any(
        c.__name__ == "Client" and c.__module__.split(".")[0] == "distributed" for c in type(obj).__mro__
    )


def _workers(executor: Any) -> int:
    """How many tasks the executor runs at once (its worker threads in all)."""
    if is_dask_client(executor):
        return max(1, int(sum(executor.nthreads().values())))
    n = getattr(executor, "_max_workers", None)
    return n if isinstance(n, int) and n > 0 else os.cpu_count() or 1


def _chunk_size(chunk_size: object, runs: int, workers: int) -> int:
    if chunk_size is None:
        return max(1, -(-runs // (CHUNKS_PER_WORKER * workers)))
    if isinstance(chunk_size, bool):
        raise _core.InvalidArgumentTypeError("chunk_size: expected an int >= 1 or None, got bool")
    try:
        n = operator.index(chunk_size)  # type: ignore[arg-type]
    except TypeError:
        raise _core.InvalidArgumentTypeError(
            f"chunk_size: expected an int >= 1 or None, got {type(chunk_size).__name__}"
        ) from None
    if n < 1:
        raise _core.InvalidArgumentError(f"chunk_size = {n}: must be an int >= 1 (or None)")
    return min(n, runs)


def chunks(runs: int, size: int) -> list[tuple[int, int]]:
    """``[(start, end), ...]``: the runs ``0..runs`` in consecutive chunks of ``size`` (the last shorter)."""
    return [(s, min(s + size, runs)) for s in range(0, runs, size)]


class _Progress:
    """Finished runs out of ``total``: a tqdm bar if tqdm is installed, else a counter on stderr."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total, self.done, self.enabled = total, 0, enabled
        self.bar: Any = None
        if enabled:
            try:
                tqdm = importlib.import_module("tqdm.auto").tqdm
            except ImportError:
                self._write()
            else:
                self.bar = tqdm(total=total, unit="run", desc="monte_carlo")

    def _write(self) -> None:
        sys.stderr.write(f"\rmonte_carlo: {self.done}/{self.total} runs")
        sys.stderr.flush()

    def update(self, n: int) -> None:
        self.done += n
        if self.bar is not None:
            self.bar.update(n)
        elif self.enabled:
            self._write()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
        elif self.enabled:
            sys.stderr.write("\n")


def _in_order(
    futures: list[Any],
    sizes: dict[Any, int],
    completed: Callable[[list[Any]], Iterable[Any]],
    progress: _Progress,
) -> list[bytes]:
    """The futures' results in submission order, each fetched once, as it completes (so a
    chunk's error is raised as soon as it is known)."""
    results: dict[Any, bytes] = {}
    for f in completed(futures):
        results[f] = f.result()
        progress.update(sizes[f])
    return [results[f] for f in futures]


def run_chunks(config: _core.MonteCarloConfig, executor: object, chunk_size: object, progress: bool) -> list[bytes]:
    """The runs of ``config`` as the bytes of its chunks, in run order (see the module doc).

    ``executor=None``: the chunks run on a thread pool of ``os.cpu_count()`` threads here.
    """
    if executor is None:
        with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
            return run_chunks(config, pool, chunk_size, progress)
    dask = is_dask_client(executor)
    if not dask and not isinstance(executor, concurrent.futures.Executor):
        raise _core.InvalidArgumentTypeError(f"executor: expected {_VALID_EXECUTORS}, got {type(executor).__name__}")
    bounds = chunks(config.runs, _chunk_size(chunk_size, config.runs, _workers(executor)))
    bar = _Progress(config.runs, progress)
    ex: Any = executor
    futures: list[Any] = []
    try:
        if dask:
            futures = [ex.submit(_run_chunk, config, s, e, pure=False) for s, e in bounds]
            completed = importlib.import_module("distributed").as_completed
        else:
            futures = [ex.submit(_run_chunk, config, s, e) for s, e in bounds]
            completed = concurrent.futures.as_completed
        return _in_order(futures, {f: e - s for f, (s, e) in zip(futures, bounds)}, completed, bar)
    finally:
        bar.close()
        for f in futures:
            f.cancel()
