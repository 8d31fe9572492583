"""
Accuracy budget of the 6-UPS: 1 µm actuators and a 0.05 mm mounting tolerance
==============================================================================

``pm_dhj.differentiation.accuracy`` linearises the forward kinematics at every pose of a grid:
how far the platform's points ``B1 .. B6`` move, in the worst case (every error at its bound,
``sum_j |J_ij| e_j``) and as an RMS (independent uniform errors), when each of the six legs
has a resolution of 1 µm, and when the first leg's base joint is mounted within 0.05 mm
(its origin's x, ``u_1_a.xyz[0]``). The map is over the platform's tilt ``rx``, ``ry`` at the
home height; the second panel says which source dominates the worst case.
"""

import matplotlib.pyplot as plt
import numpy as np

import pm_dhj
from pm_dhj.differentiation import accuracy

model = pm_dhj.load("6-ups", length_unit="mm")
angles = np.radians(np.linspace(-20, 20, 15))
RX, RY = np.meshgrid(angles, angles, indexing="ij")
grid = np.zeros(RX.shape + (6,))
grid[..., 2], grid[..., 3], grid[..., 4] = model.home_pose[2], RX, RY

actuators = accuracy(model, grid=grid, resolution="1um")
both = accuracy(model, grid=grid, resolution="1um", tolerance="u_1_a.xyz[0]=0.05mm")
print(f"{int(np.sum(actuators.status == 'ok'))} of {actuators.status.size} poses regular")
print(f"1 um legs: worst-case point displacement {1e3 * np.nanmin(actuators.worst):.2f} to "
      f"{1e3 * np.nanmax(actuators.worst):.2f} um, RMS up to "
      f"{1e3 * np.nanmax(actuators.point_rms_norm):.2f} um")
i = both.worst_pose()
d = both.dominant(i)
print(f"with the 0.05 mm mounting: worst {1e3 * both.worst[i]:.1f} um at rx = "
      f"{np.degrees(both.poses[i, 3]):.1f} deg, ry = {np.degrees(both.poses[i, 4]):.1f} deg; "
      f"{d['source']} gives {100 * d['share']:.0f} % of {d['component']}'s worst case")

fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
mesh = ax.pcolormesh(np.degrees(RY), np.degrees(RX), 1e3 * actuators.worst.reshape(RX.shape),
                     shading="nearest", cmap="viridis")
fig.colorbar(mesh, ax=ax, label="worst-case displacement of B1..B6 (um)")
ax.set_xlabel("ry (deg)")
ax.set_ylabel("rx (deg)")
ax.set_title("6-UPS, 1 um on every leg")
share = np.array([both.dominant(k)["terms"]["u_1_a.xyz[0]"] / both.dominant(k)["worst"]
                  if both.status[k] == "ok" else np.nan for k in range(both.status.size)])
mesh2 = ax2.pcolormesh(np.degrees(RY), np.degrees(RX), 100 * share.reshape(RX.shape),
                       shading="nearest", cmap="magma", vmin=0, vmax=100)
fig.colorbar(mesh2, ax=ax2, label="share of the 0.05 mm mounting in the worst case (%)")
ax2.set_xlabel("ry (deg)")
ax2.set_title("1 um legs + u_1_a.xyz[0] within 0.05 mm")
plt.show()
