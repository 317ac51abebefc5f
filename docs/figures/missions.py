"""The README's figure of issue 11: a waypoint mission and a figure-8 flown by the inverse optimal
law in the rigid-body simulator (rotor lag, gyroscopic terms, rotor limits), from Python.

    python docs/figures/missions.py      # writes docs/figures/missions_path_3d.png
"""
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

import quadctl  # noqa: E402
from quadctl import plot  # noqa: E402

# A box mission: climb, a 2 m square at 1.5 m with the yaw turning along it, back down.
square = quadctl.Waypoints(
    position=[[0, 0, 0], [0, 0, 1.5], [2, 0, 1.5], [2, 2, 1.5], [0, 2, 1.5], [0, 0, 1.5], [0, 0, 0.5]],
    time=[0, 3, 7, 11, 15, 19, 22],
    yaw=[0, 0, 0.8, 1.6, 2.4, 3.2, 3.2],
)
mission = quadctl.simulate(reference=square, model="rigid")
# The figure-8 starts at its centre already moving (a w, 2 b w, 0), w = 2 pi / period: start the
# vehicle there at that velocity (from rest, the law's first second is a hard catch-up).
lemniscate = quadctl.Lemniscate(center=[0, 0, 1.5], half_length=1.5, half_width=0.75, period=10.0)
w = 2 * np.pi / lemniscate.period
start = quadctl.State(position=lemniscate.center, velocity=[1.5 * w, 2 * 0.75 * w, 0.0])
figure8 = quadctl.simulate(reference=lemniscate, model="rigid", initial_state=start)
for name, r in (("mission", mission), ("figure-8", figure8)):
    print(f"{name}: rmse_3d {r.metrics['rmse_3d']:.4f} m, max_error {r.metrics['max_error']:.4f} m, "
          f"max_tilt {r.metrics['max_tilt']:.4f} rad")
out = Path(__file__).with_name("missions_path_3d.png")
fig = plot.path_3d([mission, figure8])
fig.axes[1].set_zlim(0.0, 2.0)  # the figure-8 is flat: without a range the axis shows 1e-5 m wiggles
fig.savefig(out, dpi=110)
print("wrote", out)
