"""`quadctl.monte_carlo`: the summary and per-run metrics, deterministic for a seed."""

from __future__ import annotations

import numpy as np

import quadctl


def test_summary_and_per_run_metrics() -> None:
    base = quadctl.SimConfig(scenario="step", duration=5.0, drag=0.1)
    mc = quadctl.monte_carlo(base, runs=12, seed=5)
    s = mc.summary
    assert len(mc) == s["runs"] == 12
    assert s["converged"] + (s["runs"] - s["converged"]) == 12
    assert s["converged_share"] == s["converged"] / 12
    assert set(s["rmse_3d"]) == {"count", "min", "p5", "p50", "p95", "max"}
    runs = mc.runs
    assert [r["index"] for r in runs] == list(range(12))
    m = mc.metrics
    assert m["rmse_3d"].shape == (12,) and m["rmse"].shape == (12, 3)
    # Outcomes: finished in control, lost control (error > 5 m or tilt > 90 deg), diverged (NaN).
    outcomes = [r["outcome"] for r in runs]
    assert set(outcomes) <= {"finished", "lost_control", "diverged"}
    assert s["lost_control"] == outcomes.count("lost_control") and s["diverged"] == outcomes.count("diverged")
    assert s["lost_control_distance"] == 5.0 and s["lost_control_share"] == s["lost_control"] / 12
    # The within shares count the runs whose largest error over the last second is within 0.1 / 0.3 m.
    fwe = m["final_window_error"]
    assert [w["bound"] for w in s["within"]] == [0.1, 0.3]
    for w in s["within"]:
        assert w["count"] == int((fwe <= w["bound"]).sum()) and w["share"] == w["count"] / 12
    np.testing.assert_array_equal(m["converged"], fwe <= 0.1)
    finished = [r for r in runs if r["metrics"] is not None]
    np.testing.assert_array_equal(m["rmse_3d"][[r["index"] for r in finished]], [r["metrics"]["rmse_3d"] for r in finished])
    assert s["rmse_3d"]["min"] == np.nanmin(m["rmse_3d"])
    assert s["rmse_3d"]["max"] == np.nanmax(m["rmse_3d"])
    assert np.nanpercentile(m["rmse_3d"], 50) == s["rmse_3d"]["p50"]
    np.testing.assert_array_equal(m["converged"], [r["converged"] for r in runs])
    # Perturbations are drawn per run within the spreads.
    scales = np.array([r["mass_scale"] for r in runs])
    assert (np.abs(scales - 1) <= 0.1).all() and len(set(scales)) == 12
    assert any(np.hypot(*r["wind_mean"][:2]) > 0 for r in runs)


def test_deterministic_for_a_seed() -> None:
    a = quadctl.monte_carlo("step", runs=4, seed=1)
    b = quadctl.monte_carlo("step", runs=4, seed=1)
    c = quadctl.monte_carlo("step", runs=4, seed=2)
    assert a.runs == b.runs
    assert a.runs != c.runs


def test_one_run_is_a_simulate() -> None:
    mc = quadctl.monte_carlo("step", runs=1, seed=3, mass_spread=0.0, inertia_spread=0.0)
    r = mc.runs[0]
    assert r["mass_scale"] == 1.0 and r["inertia_scale"] == [1.0, 1.0, 1.0]
    single = quadctl.simulate("step", seed=r["seed"])
    assert r["metrics"] == single.metrics
