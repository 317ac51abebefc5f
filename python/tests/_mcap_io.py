"""Reading a quadctl MCAP log's /telemetry back into the arrays of a SimResult."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from mcap.reader import make_reader

XYZ = ("x", "y", "z")
RPY = ("roll", "pitch", "yaw")


def telemetry(path: str | Path) -> list[dict]:
    with open(path, "rb") as f:
        reader = make_reader(f)
        return [json.loads(m.data) for _, _, m in reader.iter_messages(topics=["/telemetry"])]


def arrays_from_mcap(path: str | Path) -> dict[str, np.ndarray]:
    """The SimResult arrays, rebuilt from the JSON telemetry (serde_json writes the shortest
    round-trip representation of each f64, so the numbers come back bit for bit)."""
    msgs = telemetry(path)

    def col(get) -> np.ndarray:  # type: ignore[no-untyped-def]
        return np.array([get(m) for m in msgs], dtype=np.float64)

    def vec(get, keys) -> np.ndarray:  # type: ignore[no-untyped-def]
        return np.array([[get(m)[k] for k in keys] for m in msgs], dtype=np.float64)

    return {
        "t": col(lambda m: m["t"]),
        "position": vec(lambda m: m["state"]["position"], XYZ),
        "velocity": vec(lambda m: m["state"]["velocity"], XYZ),
        "attitude": vec(lambda m: m["state"]["attitude"], RPY),
        "attitude_rate": vec(lambda m: m["state"]["attitude_rate"], RPY),
        "position_ref": vec(lambda m: m["reference"]["position"], XYZ),
        "velocity_ref": vec(lambda m: m["reference"]["velocity"], XYZ),
        "attitude_ref": vec(lambda m: m["diagnostics"]["attitude_ref"], RPY),
        "thrust": col(lambda m: m["command"]["u1"]),
        "torque": vec(lambda m: m["command"], ("u2", "u3", "u4")),
        "rotor_speed": vec(lambda m: m["command"]["rotor_speed"], ("r1", "r2", "r3", "r4")),
        "chi_z": vec(lambda m: m["diagnostics"]["chi_z"], ("z", "vz")),
        "chi_p": vec(lambda m: m["diagnostics"]["chi_p"], ("x", "y", "vx", "vy")),
        "lyapunov_z": col(lambda m: m["diagnostics"]["V_z"]),
        "lyapunov_p": col(lambda m: m["diagnostics"]["V_p"]),
        "v1": col(lambda m: m["diagnostics"]["v1"]),
        "gamma_alt": col(lambda m: m["diagnostics"]["gamma_alt"]),
        "u_p": vec(lambda m: m["diagnostics"]["u_p"], ("u11", "u22")),
        "gamma_pos": col(lambda m: m["diagnostics"]["gamma_pos"]),
        "flags": np.array([m["diagnostics"]["flags"] for m in msgs], dtype=np.uint32),
    }


def assert_bitwise_equal(result_arrays: dict[str, np.ndarray], mcap_arrays: dict[str, np.ndarray]) -> None:
    assert set(mcap_arrays) <= set(result_arrays)
    for name, b in mcap_arrays.items():
        a = result_arrays[name]
        assert a.shape == b.shape, (name, a.shape, b.shape)
        # Bit for bit: compare the IEEE-754 bit patterns, not values with a tolerance.
        if a.dtype == np.float64:
            assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), name
        else:
            assert np.array_equal(a, b), name
