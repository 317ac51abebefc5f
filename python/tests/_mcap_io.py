"""Reading a quadctl MCAP log's /telemetry back into the arrays of a SimResult.

Where each trace column is in a /telemetry message comes from the file itself: the
``trace_paths`` entry of its ``quadctl.run`` metadata (quadctl_sim::mcap::TRACE_PATHS), so a new
trace column needs no change here."""

from __future__ import annotations

import json
from functools import reduce
from pathlib import Path
from typing import Any

import numpy as np
from mcap.reader import make_reader


def telemetry(path: str | Path) -> list[dict[str, Any]]:
    with open(path, "rb") as f:
        reader = make_reader(f)
        return [json.loads(m.data) for _, _, m in reader.iter_messages(topics=["/telemetry"])]


def trace_paths(path: str | Path) -> dict[str, list[str]]:
    """``{column: [dotted /telemetry path of each component]}`` from the file's metadata."""
    with open(path, "rb") as f:
        for record in make_reader(f).iter_metadata():
            if record.name == "quadctl.run":
                paths: dict[str, list[str]] = json.loads(record.metadata["trace_paths"])
                return paths
    raise AssertionError(f"{path}: no quadctl.run metadata record")


def arrays_from_mcap(path: str | Path) -> dict[str, np.ndarray]:
    """The SimResult arrays, rebuilt from the JSON telemetry (serde_json writes the shortest
    round-trip representation of each f64, so the numbers come back bit for bit). A column of
    one path is 1-D; integer values (the flag bits) come back as uint32."""
    msgs = telemetry(path)

    def leaf(m: dict[str, Any], dotted: str) -> Any:
        return reduce(lambda v, key: v[key], dotted.split("."), m)

    arrays = {}
    for column, paths in trace_paths(path).items():
        rows = [[leaf(m, p) for p in paths] for m in msgs]
        ints = bool(rows) and all(type(v) is int for row in rows for v in row)
        a = np.array(rows, dtype=np.uint32 if ints else np.float64)
        arrays[column] = a[:, 0] if len(paths) == 1 else a
    return arrays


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
