"""`quadctl.Event` and `events=`: construction and typed errors, the effect of each event on the
trace (the Rust crate's formulas), determinism, pickling, and the MCAP `/events` channel read
back by the official `mcap` reader and checked against its schema."""

from __future__ import annotations

import json
import math
import pickle
import sys
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest
from mcap.reader import make_reader

import quadctl
from quadctl import Event
from _mcap_io import arrays_from_mcap, assert_bitwise_equal

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "mcap"))
from check_mcap import check_file  # noqa: E402

G = 9.806  # [m/s^2], the paper's g
# k_ez = 1 / sqrt(gamma_z) with Q_z = I, gamma_z = 0.03 (Table 1): the altitude gain [s^-2].
K_Z = 1.0 / math.sqrt(0.03)
# 70 s after the event the altitude transient is below 1e-30 m; what is left is rounding
# (1.6e-13 m measured). crates/quadctl-sim/tests/events.rs derives both tolerances.
STEADY_Z = 1e-9  # [m]


def test_constructors_properties_and_round_trips() -> None:
    m = Event.mass_step(t=5.0, factor=1.2)
    assert (m.kind, m.t, m.factor, m.scale_inertia, m.force, m.mean) == ("mass_step", 5.0, 1.2, False, None, None)
    assert Event.mass_step(5.0, 1.2, scale_inertia=True).scale_inertia
    b = Event.thrust_factor_step(t=3, factor=0.8)
    assert (b.kind, b.factor) == ("thrust_factor_step", 0.8)
    f = Event.external_force([0.5, 0.0, -2.0])
    assert f.kind == "external_force" and f.t == 0.0 and f.factor is None
    np.testing.assert_array_equal(f.force, [0.5, 0.0, -2.0])
    w = Event.wind_step(t=np.float64(2.0), mean=np.array([1.0, 2.0, 0.0]))
    np.testing.assert_array_equal(w.mean, [1.0, 2.0, 0.0])
    for e in (m, b, f, w, Event.mass_step(1, 2, scale_inertia=True)):
        assert Event(**e.to_dict()) == e
        assert pickle.loads(pickle.dumps(e)) == e
        assert repr(e).startswith(f"Event.{e.kind}(")
    assert m != Event.mass_step(t=5.0, factor=1.21)
    assert m.to_dict() == {"kind": "mass_step", "t": 5.0, "factor": 1.2, "scale_inertia": False}


@pytest.mark.parametrize(
    ("call", "exc", "message"),
    [
        (lambda: Event.mass_step(t=1.0, factor=20.0), quadctl.InvalidConfigError, "event.factor = 20: must be finite, in [0.1, 10]"),
        (lambda: Event.mass_step(t=-1.0, factor=1.2), quadctl.InvalidConfigError, "event.t = -1"),
        (lambda: Event.thrust_factor_step(t=1.0, factor=0.0), quadctl.InvalidConfigError, "in [0.1, 2]"),
        (lambda: Event.external_force([0.0, 0.0, 500.0]), quadctl.InvalidConfigError, "event.force[2] = 500"),
        (lambda: Event.external_force([1.0, 2.0]), quadctl.InvalidArgumentError, "force: expected shape (3,)"),
        (lambda: Event.wind_step(1.0, [np.nan, 0, 0]), quadctl.InvalidArgumentError, "mean: every entry must be finite"),
        (lambda: Event.mass_step(t="1", factor=1.2), quadctl.InvalidArgumentTypeError, "t: expected a real number"),
        (lambda: Event.mass_step(1.0, 1.2, scale_inertia=1), quadctl.InvalidArgumentTypeError, "scale_inertia: expected a bool"),
        (lambda: Event("gust", 1.0), quadctl.InvalidArgumentError, "kind: unknown event kind"),
        (lambda: Event("thrust_factor_step", 1.0, force=[1, 2, 3]), quadctl.InvalidArgumentError, "force: not a field"),
        (lambda: Event("wind_step", 1.0), quadctl.InvalidArgumentError, "mean: required"),
        (lambda: quadctl.simulate("step", events=[Event.mass_step(11.0, 1.2)]), quadctl.InvalidConfigError, "events[0].t = 11: must be finite, in [0, duration]"),
        (lambda: quadctl.simulate("step", events=[Event.wind_step(1.0, [1, 0, 0])]), quadctl.InvalidConfigError, "options.drag"),
        (lambda: quadctl.simulate("step", events=[Event.mass_step(1.0, 1.1), {"kind": "mass_step"}]), quadctl.InvalidArgumentTypeError, "events[1]: expected a quadctl.Event"),
        (lambda: quadctl.simulate("step", events=Event.mass_step(1.0, 1.1)), quadctl.InvalidArgumentTypeError, "wrap a single event in a list"),
        (lambda: quadctl.simulate("step", events=[Event.mass_step(1.0, 1.0)] * 9), quadctl.InvalidArgumentError, "events: at most 8 events, got 9"),
        (lambda: quadctl.monte_carlo("step", runs=2, lost_control_distance=0.0), quadctl.InvalidConfigError, "lost_control_distance"),
    ],
)
def test_bad_events_raise_typed_errors_naming_the_argument(call: Callable[[], Any], exc: type[BaseException], message: str) -> None:
    with pytest.raises(exc) as info:
        call()
    assert message in str(info.value)
    if exc is quadctl.InvalidConfigError:
        assert isinstance(info.value, ValueError)


def test_mass_step_sags_the_altitude_by_the_formula() -> None:
    # 20 % payload at hover: e_z = -g (1.2 - 1) / k_ez = -1.70 x 0.2 = -0.340 m.
    r = quadctl.simulate("step", duration=80.0, events=[Event.mass_step(t=10.0, factor=1.2)])
    assert abs(r.error[-1, 2] - (-G * 0.2 / K_Z)) < STEADY_Z
    # Nothing changes before the event's tick (10 000): the first difference is the next sample.
    plain = quadctl.simulate("step", duration=80.0)
    differs = np.flatnonzero((r.position != plain.position).any(axis=1))
    assert differs[0] == 10_001
    [applied] = r.events
    assert (applied["tick"], applied["t"], applied["mass_scale"], applied["thrust_scale"]) == (10_000, 10.0, 1.2, 1.0)
    assert applied["event"] == Event.mass_step(t=10.0, factor=1.2)


def test_thrust_factor_step_and_force_follow_their_formulas_in_both_models() -> None:
    for model in ("paper", "rigid"):
        r = quadctl.simulate("step", model=model, duration=80.0, events=[Event.thrust_factor_step(t=10.0, factor=0.8)])
        assert abs(r.error[-1, 2] - (-G * (1 / 0.8 - 1) / K_Z)) < STEADY_Z, model
        r = quadctl.simulate("step", model=model, duration=80.0, events=[Event.external_force([0.0, 0.0, -2.0], t=10.0)])
        assert abs(r.error[-1, 2] - (-2.0 / K_Z)) < STEADY_Z, model


def test_events_in_config_compare_and_pickle() -> None:
    events = [Event.wind_step(0.8, [-1.0, 2.0, 0.0]), Event.mass_step(1.2, 1.15, scale_inertia=True), Event.external_force([0.3, -0.2, -0.5], t=2.0)]
    c = quadctl.SimConfig("circle", duration=3.0, drag=0.1, wind={"gust_std": 0.8}, seed=7, events=events)
    assert c.events == events
    assert c.to_dict()["events"] == events
    assert pickle.loads(pickle.dumps(c)) == c
    assert c.replace(events=[]).events == []
    a, b = quadctl.simulate(c), quadctl.simulate(c)
    for name in a.arrays():
        np.testing.assert_array_equal(a.arrays()[name], b.arrays()[name], err_msg=name)
    assert a.events == b.events and [e["tick"] for e in a.events] == [800, 1200, 2000]
    back = pickle.loads(pickle.dumps(a))
    assert back.events == a.events
    runs = quadctl.compare(c)
    assert all(len(r.events) == 3 for r in runs)


def _events_topic(path: Path) -> list[dict[str, Any]]:
    with open(path, "rb") as f:
        reader = make_reader(f)
        return [json.loads(m.data) for _, _, m in reader.iter_messages(topics=["/events"])]


def test_mcap_events_channel_round_trip(tmp_path: Path) -> None:
    events = [
        Event.external_force([0.0, 0.5, -1.0]),
        Event.mass_step(t=0.1, factor=1.2),
        Event.thrust_factor_step(t=0.2, factor=0.9),
        Event.wind_step(t=0.30004, mean=[1.0, 0.0, 0.0]),
    ]
    live = tmp_path / "live.mcap"
    r = quadctl.simulate("step", duration=0.5, drag=0.1, events=events, mcap=live)
    info = check_file(live)
    assert info["topics"]["/events"] == 4
    assert info["schemas"]["/events"] == "quadctl.Event"
    msgs = _events_topic(live)
    assert [m["kind"] for m in msgs] == ["external_force", "mass_step", "thrust_factor_step", "wind_step"]
    assert [m["tick"] for m in msgs] == [e["tick"] for e in r.events] == [0, 100, 200, 301]
    assert msgs[-1]["scheduled_t"] == 0.30004 and msgs[-1]["t"] == r.events[-1]["t"]
    assert (msgs[-1]["mass_scale"], msgs[-1]["thrust_scale"]) == (1.2, 0.9)
    assert msgs[-1]["wind_mean"] == {"x": 1.0, "y": 0.0, "z": 0.0}
    assert_bitwise_equal(r.arrays(), arrays_from_mcap(live))
    again = tmp_path / "again.mcap"
    r.to_mcap(again)
    assert _events_topic(again) == msgs
    # No events: no /events channel at all.
    plain = tmp_path / "plain.mcap"
    quadctl.simulate("step", duration=0.1, mcap=plain)
    assert "/events" not in check_file(plain)["topics"]


def test_monte_carlo_counts_lost_control_apart_from_divergence() -> None:
    # The battery collapses to 20 % of its thrust factor at t = 1 s: at most 0.2 x 39.3 N < m g,
    # so every run falls past 5 m of error (before 3.3 s), none diverges, none ends within 0.3 m.
    base = quadctl.SimConfig("step", duration=6.0, events=[Event.thrust_factor_step(t=1.0, factor=0.2)])
    mc = quadctl.monte_carlo(base, runs=4, seed=3)
    s = mc.summary
    assert (s["runs"], s["lost_control"], s["diverged"], s["converged"]) == (4, 4, 0, 0)
    assert (s["lost_control_share"], s["diverged_share"], s["lost_control_distance"]) == (1.0, 0.0, 5.0)
    assert s["within"] == [{"bound": 0.1, "count": 0, "share": 0.0}, {"bound": 0.3, "count": 0, "share": 0.0}]
    for r in mc.runs:
        assert r["outcome"] == "lost_control" and r["lost_control_cause"] == "position_error"
        assert 1.0 < r["lost_control_t"] < 3.3
        assert r["metrics"] is not None and r["final_window_error"] > 5.0
    assert mc.metrics["lost_control"].tolist() == [True] * 4
    lenient = quadctl.monte_carlo(base, runs=4, seed=3, lost_control_distance=1e3)
    assert lenient.summary["lost_control"] == 0
    assert {r["outcome"] for r in lenient.runs} == {"finished"}
