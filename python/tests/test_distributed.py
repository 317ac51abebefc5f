"""`quadctl.monte_carlo(..., executor=...)`: chunks on a Dask LocalCluster of 2 worker processes
and on a ProcessPoolExecutor give the in-process batch bit for bit; dispersion laws, per-run
columns, `to_pandas`, and the typed errors of bad executors, chunk sizes and distributions."""

from __future__ import annotations

import concurrent.futures
import os
import pickle
import subprocess
import sys
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest

import quadctl
from quadctl import _distributed


def _dask() -> Any:
    # CI installs the dask extra and must run these tests; elsewhere they skip without dask.
    if os.environ.get("CI"):
        import dask.distributed

        return dask.distributed
    return pytest.importorskip("dask.distributed")


def _batch(runs: int = 120) -> quadctl.MonteCarloConfig:
    """Short runs that disperse every kind of quantity."""
    base = quadctl.SimConfig(scenario="step", duration=2.0, drag=0.1, noise={"position_std": 0.01}, wind={"gust_std": 0.2})
    return quadctl.MonteCarloConfig(
        base=base,
        runs=runs,
        seed=7,
        converged_window=0.5,
        dispersion=quadctl.Dispersion(
            mass_scale=quadctl.Normal(1.0, 0.05, 0.9, 1.1),
            thrust_factor_scale=quadctl.Uniform(0.95, 1.05),
            gust_std=quadctl.Uniform(0.0, 0.5),
            noise_scale=quadctl.Uniform(0.5, 2.0),
            initial_position=quadctl.Uniform(-0.2, 0.2),
            initial_attitude=quadctl.Normal(0.0, 0.02, -0.05, 0.05),
        ),
    )


def assert_bit_identical(a: quadctl.MonteCarloResult, b: quadctl.MonteCarloResult) -> None:
    assert a.config == b.config and len(a) == len(b)
    assert a.summary == b.summary
    assert a.runs == b.runs
    for name, col in a.table.items():
        other = b.table[name]
        assert col.dtype == other.dtype and col.shape == other.shape, name
        assert col.tobytes() == other.tobytes(), name  # bit patterns, NaN included
    for name, col in a.metrics.items():
        assert col.tobytes() == b.metrics[name].tobytes(), name


@pytest.fixture(scope="module")
def in_process() -> quadctl.MonteCarloResult:
    return quadctl.monte_carlo(_batch())


@pytest.fixture(scope="module")
def dask_client() -> Iterator[Any]:
    distributed = _dask()
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        yield client


def test_dask_local_cluster_is_bit_identical(dask_client: Any, in_process: quadctl.MonteCarloResult) -> None:
    assert len(dask_client.scheduler_info()["workers"]) == 2
    assert _distributed.is_dask_client(dask_client)
    got = quadctl.monte_carlo(_batch(), executor=dask_client)
    assert_bit_identical(in_process, got)
    # Uneven chunks: still the same runs.
    got = quadctl.monte_carlo(_batch(), executor=dask_client, chunk_size=13)
    assert_bit_identical(in_process, got)


def test_dask_chunks_ran_in_the_workers(dask_client: Any) -> None:
    # Each chunk is a task in a worker process (not this one), one thread each.
    cfg = _batch(runs=8)
    futures = [dask_client.submit(_distributed._run_chunk, cfg, s, e, pure=False) for s, e in _distributed.chunks(8, 4)]
    pids = dask_client.run(os.getpid)
    assert os.getpid() not in pids.values() and len(set(pids.values())) == 2
    parts = dask_client.gather(futures)
    assert_bit_identical(cfg.run(), cfg._summarize(parts))


def test_process_pool_is_bit_identical(in_process: quadctl.MonteCarloResult, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "tqdm", None)  # the fallback counter, whether or not tqdm is installed
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as pool:
        got = quadctl.monte_carlo(_batch(), executor=pool, chunk_size=7, progress=True)
    assert_bit_identical(in_process, got)
    err = capsys.readouterr().err
    assert "monte_carlo: 0/120 runs" in err and err.endswith("monte_carlo: 120/120 runs\n")
    assert err.count("\r") == 1 + -(-120 // 7)  # the start and one update per chunk


def test_threads_and_progress_in_process(in_process: quadctl.MonteCarloResult, capsys: pytest.CaptureFixture[str]) -> None:
    with concurrent.futures.ThreadPoolExecutor(max_workers=3) as pool:
        assert_bit_identical(in_process, quadctl.monte_carlo(_batch(), executor=pool, chunk_size=50))
    assert capsys.readouterr().err == ""  # progress is off by default
    # No executor, but chunks asked for: a thread pool here, the same numbers.
    assert_bit_identical(in_process, quadctl.monte_carlo(_batch(), chunk_size=1000))


def test_default_chunks_give_each_worker_several() -> None:
    assert _distributed._chunk_size(None, 1000, 2) == 125
    assert _distributed._chunk_size(None, 3, 2) == 1
    assert _distributed._chunk_size(500, 100, 2) == 100
    assert _distributed.chunks(10, 4) == [(0, 4), (4, 8), (8, 10)]


def test_bad_executor_and_chunk_size() -> None:
    cases: list[tuple[dict[str, Any], type[Exception], str]] = [
        ({"executor": object()}, quadctl.InvalidArgumentTypeError,
         r"executor: expected None, a dask.distributed.Client or a concurrent.futures.Executor, got object"),
        ({"executor": "dask"}, quadctl.InvalidArgumentTypeError, r"executor: .* got str"),
        ({"chunk_size": 0}, quadctl.InvalidArgumentError, r"chunk_size = 0: must be an int >= 1"),
        ({"chunk_size": 2.5}, quadctl.InvalidArgumentTypeError, r"chunk_size: expected an int >= 1 or None, got float"),
        ({"chunk_size": True}, quadctl.InvalidArgumentTypeError, r"chunk_size: .* got bool"),
        ({"progress": 1}, quadctl.InvalidArgumentTypeError, r"progress: expected a bool"),
    ]
    for kwargs, exc, match in cases:
        with pytest.raises(exc, match=match):
            quadctl.monte_carlo("step", runs=2, **kwargs)


def test_dask_is_recognised_without_importing_it() -> None:
    class Client:  # what a subclass of distributed's Client looks like, by class
        pass

    Client.__module__ = "distributed.client"

    class MyClient(Client):
        pass

    assert _distributed.is_dask_client(MyClient()) and not _distributed.is_dask_client(concurrent.futures.ThreadPoolExecutor)
    code = "import sys, quadctl, quadctl._distributed; assert not {'dask', 'distributed'} & set(sys.modules)"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_chunk_function_pickles_by_reference() -> None:
    blob = pickle.dumps(_distributed._run_chunk)
    assert b"quadctl._distributed" in blob and b"_run_chunk" in blob and len(blob) < 100
    cfg = _batch(runs=5)
    assert pickle.loads(pickle.dumps(cfg)) == cfg
    assert pickle.loads(pickle.dumps(cfg.dispersion)) == cfg.dispersion
    assert pickle.loads(pickle.dumps(quadctl.Fixed())) == quadctl.Fixed()


def test_chunks_must_cover_every_run_once() -> None:
    cfg = _batch(runs=6)
    a, b = cfg._run_range(0, 3), cfg._run_range(3, 6)
    assert_bit_identical(cfg.run(), cfg._summarize([a, b]))
    with pytest.raises(quadctl.InvalidArgumentError, match=r"chunks: must hold the runs 0..6 once each, in order \(3 runs given\)"):
        cfg._summarize([a])
    with pytest.raises(quadctl.InvalidArgumentError, match="chunks: must hold"):
        cfg._summarize([b, a])
    with pytest.raises(quadctl.InvalidArgumentError, match=r"chunks\[1\]: not the bytes"):
        cfg._summarize([a, b[:-1]])
    with pytest.raises(quadctl.InvalidArgumentTypeError, match=r"chunks\[0\]: expected the bytes"):
        cfg._summarize(["x"])  # type: ignore[list-item]
    with pytest.raises(quadctl.InvalidConfigError, match="range"):
        cfg._run_range(4, 9)


def test_dispersion_draws_stay_within_their_laws(in_process: quadctl.MonteCarloResult) -> None:
    t = in_process.table
    assert set(t) == {
        "index", "seed", "outcome", "converged", "outcome_t", "mass_scale", "inertia_scale",
        "thrust_factor_scale", "rotor_time_constant", "wind_mean", "gust_std", "noise_std",
        "initial_position", "initial_velocity", "initial_attitude", "initial_attitude_rate",
        "rmse_3d", "max_error", "final_error", "settling_time", "max_tilt", "final_window_error",
    }
    np.testing.assert_array_equal(t["index"], np.arange(120))
    assert (t["thrust_factor_scale"] >= 0.95).all() and (t["thrust_factor_scale"] < 1.05).all()
    assert (t["gust_std"] >= 0).all() and (t["gust_std"] < 0.5).all() and len(set(t["gust_std"])) == 120
    # Mass: the legacy +-10 % spread times the truncated normal in [0.9, 1.1].
    assert (np.abs(t["mass_scale"] - 1) <= 0.21).all()
    # Noise scale in [0.5, 2) of the base's 0.01 m; the other noise levels stay 0.
    assert (t["noise_std"][:, 0] >= 0.005).all() and (t["noise_std"][:, 0] < 0.02).all()
    assert (t["noise_std"][:, 1:] == 0).all()
    assert (np.abs(t["initial_position"]) <= 0.2).all() and (t["initial_velocity"] == 0).all()
    assert (np.abs(t["initial_attitude"]) <= 0.05).all() and np.std(t["initial_attitude"]) > 0.005
    assert set(t["outcome"]) <= {0, 1, 2} and quadctl.OUTCOME_NAMES == ("finished", "lost_control", "diverged")
    np.testing.assert_array_equal(t["converged"], in_process.metrics["converged"])
    np.testing.assert_array_equal(t["rmse_3d"], in_process.metrics["rmse_3d"])
    # Per-quantity arguments are the same batch as the Dispersion.
    d = _batch().dispersion
    same = quadctl.monte_carlo(_batch().base, runs=120, seed=7, converged_window=0.5, **{k: v for k, v in d.to_dict().items()})
    assert_bit_identical(in_process, same)


def test_to_pandas(in_process: quadctl.MonteCarloResult, monkeypatch: pytest.MonkeyPatch) -> None:
    pd = pytest.importorskip("pandas") if not os.environ.get("CI") else __import__("pandas")
    df = in_process.to_pandas()
    assert len(df) == 120 and list(df["outcome"].cat.categories) == list(quadctl.OUTCOME_NAMES)
    np.testing.assert_array_equal(df["rmse_3d"], in_process.table["rmse_3d"])
    np.testing.assert_array_equal(df["initial_attitude_theta"], in_process.table["initial_attitude"][:, 1])
    np.testing.assert_array_equal(df["noise_std_position"], in_process.table["noise_std"][:, 0])
    assert isinstance(df, pd.DataFrame) and "inertia_scale_z" in df and "wind_mean_x" in df
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=r"to_pandas needs pandas: pip install pandas"):
        in_process.to_pandas()


def test_config_in_and_out() -> None:
    cfg = _batch(runs=4)
    assert_bit_identical(cfg.run(), quadctl.monte_carlo(cfg))
    with pytest.raises(quadctl.InvalidArgumentError, match=r"base is a MonteCarloConfig: .*\(runs=\)"):
        quadctl.monte_carlo(cfg, runs=3)
    # A new base without drag: the wind default follows it (0); an explicit value stays.
    assert cfg.wind_speed_max == 2.0 and cfg.replace(base=quadctl.SimConfig(duration=2.0), dispersion=None).wind_speed_max == 0.0
    assert cfg.replace(wind_speed_max=0.5).replace(runs=5).wind_speed_max == 0.5


def test_bad_distributions_name_the_argument() -> None:
    U, N = quadctl.Uniform, quadctl.Normal
    cases: list[tuple[Any, type[Exception], str]] = [
        (lambda: U(1.0, 0.5), quadctl.InvalidArgumentError, r"Uniform.high = 0.5: must be > low = 1"),
        (lambda: U(0.9), quadctl.InvalidArgumentError, r"Uniform.high: required, a finite real number"),
        (lambda: U(float("nan"), 1.0), quadctl.InvalidArgumentError, r"Uniform.low: required"),
        (lambda: U(0.0, float("inf")), quadctl.InvalidArgumentError, r"Uniform.high = inf: must be finite"),
        (lambda: U("a", 1.0), quadctl.InvalidArgumentTypeError, r"Uniform.low: expected a real number"),
        (lambda: N(2.0, 0.1, 0.0, 1.0), quadctl.InvalidArgumentError, r"Normal.mean = 2: must be in \[low, high\]"),
        (lambda: N(0.5, -0.1, 0.0, 1.0), quadctl.InvalidArgumentError, r"Normal.std = -0.1: must be >= 0"),
        (lambda: quadctl.monte_carlo("step", runs=2, mass_scale=U(0.01, 2.0)), quadctl.InvalidConfigError,
         r"dispersion.mass_scale.low = 0.01.*\[0.1, 10\]"),
        (lambda: quadctl.monte_carlo("step", runs=2, thrust_factor_scale=1.0), quadctl.InvalidArgumentTypeError,
         r"dispersion.thrust_factor_scale: expected quadctl.Fixed\(\), quadctl.Uniform\(low, high\), .* got float"),
        (lambda: quadctl.monte_carlo("step", runs=2, gust_std=U(0.0, 1.0)), quadctl.InvalidConfigError, "base.options.drag"),
        (lambda: quadctl.monte_carlo("step", runs=2, dispersion=quadctl.Dispersion(), mass_scale=U(0.9, 1.1)),
         quadctl.InvalidArgumentError, r"dispersion: give a Dispersion or its fields as arguments \(mass_scale=\), not both"),
        (lambda: quadctl.Dispersion(gust_std=(0.0, 1.0)), quadctl.InvalidArgumentTypeError, r"dispersion.gust_std: .* got tuple"),
    ]
    for call, exc, match in cases:
        with pytest.raises(exc, match=match):
            call()
    assert quadctl.Dispersion(mass_scale=None) == quadctl.Dispersion(mass_scale=quadctl.Fixed()) == quadctl.Dispersion()
