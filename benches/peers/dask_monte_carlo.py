"""Wall time of `quadctl.monte_carlo("step", runs=1000, seed=7)` in process (rayon, 2 threads)
and on a Dask LocalCluster of 1 and 2 worker processes (1 thread each), the per-task overhead
of the cluster, and a check that every way gives the same numbers bit for bit.

    .venv/bin/pip install ".[dask]"
    .venv/bin/python benches/peers/dask_monte_carlo.py [--runs 1000] [--repeat 3]

Prints one line per case: best and median wall time of the repeats, and the CPU seconds the
runs got per wall second ("cores": this process's CPU time in process, the workers' in
Dask), with the load average before and after. On a shared machine the cores column says how
much of the 2 cores the runs really had, which bounds any speed-up.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from collections.abc import Callable
from typing import Any

# The in-process case: rayon reads this when its pool starts (the first batch).
os.environ.setdefault("RAYON_NUM_THREADS", "2")


def _times(f: Callable[[], Any], repeat: int, cpu: Callable[[], float] = time.process_time) -> tuple[list[float], float, Any]:
    """Wall times of `repeat` calls, the CPU seconds per wall second over all, the last result."""
    out, last = [], None
    c0 = cpu()
    for _ in range(repeat):
        t0 = time.perf_counter()
        last = f()
        out.append(time.perf_counter() - t0)
    return out, (cpu() - c0) / sum(out), last


def _same(a: Any, b: Any) -> bool:
    return a.summary == b.summary and all(a.table[k].tobytes() == b.table[k].tobytes() for k in a.table)


def _noop(i: int) -> int:
    return i


def main() -> None:
    import quadctl
    from dask.distributed import Client, LocalCluster

    p = argparse.ArgumentParser()
    p.add_argument("--runs", type=int, default=1000)
    p.add_argument("--repeat", type=int, default=3)
    args = p.parse_args()
    runs, repeat = args.runs, args.repeat
    print(f"load average before: {os.getloadavg()}, cpus: {os.cpu_count()}")
    print(f'quadctl.monte_carlo("step", runs={runs}, seed=7), {repeat} repeats, best / median [s]')

    def line(name: str, ts: list[float], cores: float, extra: str = "") -> float:
        best, med = min(ts), statistics.median(ts)
        print(f"  {name:<34} {best:7.2f} / {med:7.2f}   cores {cores:4.2f}  {extra}")
        return med

    ts, cores, reference = _times(lambda: quadctl.monte_carlo("step", runs=runs, seed=7), repeat)
    threads = line(f"in process, rayon {os.environ['RAYON_NUM_THREADS']} threads", ts, cores)
    tenth = max(1, runs // 10)
    ts, cores, _ = _times(lambda: quadctl.monte_carlo("step", runs=tenth, seed=7, chunk_size=runs), repeat)
    line(f"in process, 1 thread, {tenth} runs", ts, cores, f"= {statistics.median(ts) * runs / tenth:.2f} s for {runs} runs")

    medians = {}
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
            with Client(cluster) as client:
                quadctl.monte_carlo("step", runs=2 * workers, seed=7, executor=client)  # warm the workers' imports

                def workers_cpu() -> float:
                    return float(sum(client.run(time.process_time).values()))

                ts, cores, got = _times(lambda: quadctl.monte_carlo("step", runs=runs, seed=7, executor=client), repeat, workers_cpu)
                medians[workers] = line(
                    f"Dask, {workers} worker process{'es' if workers > 1 else ''}", ts, cores,
                    f"identical: {_same(reference, got)}, {-(-runs // -(-runs // (4 * workers)))} chunks",
                )
                if workers == 2:
                    n = 200
                    ts, cores, _ = _times(lambda: client.gather([client.submit(_noop, i, pure=False) for i in range(n)]), repeat)
                    print(f"  {'Dask no-op task, round trip':<34} {min(ts) / n * 1e3:7.2f} / {statistics.median(ts) / n * 1e3:7.2f}  ms per task ({n} tasks)")
                    ts, cores, _ = _times(
                        lambda: quadctl.monte_carlo("step", runs=tenth, seed=7, executor=client, chunk_size=1), repeat, workers_cpu
                    )
                    fine = statistics.median(ts) / tenth
                    coarse = medians[2] / runs
                    print(
                        f"  {'Dask, 2 workers, 1 run per task':<34} {fine * 1e3:7.2f} ms per run against {coarse * 1e3:.2f} ms "
                        f"with {-(-runs // 8)} runs per task: {(fine - coarse) * 2e3:.2f} ms overhead per task and worker"
                    )
    print(
        f"speed-up of 2 Dask workers over 1: {medians[1] / medians[2]:.2f}x; "
        f"wall time of 2 Dask workers / in process (2 threads): {medians[2] / threads:.2f}"
    )
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
