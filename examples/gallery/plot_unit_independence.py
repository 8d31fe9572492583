"""
cond(G) changes with the length unit, cond(J_dh) does not
=========================================================

The bundled 2PUS-2PRS (TyTzRxRy) over a coarse slice of the paper's workspace, in metres and
in millimetres. The conventional ``cond(G)`` of the screw-based inverse Jacobian mixes forces
and moments and changes by orders of magnitude with the unit; the dimensionally homogeneous
``J_dh = S V_p J_a`` gives the same map in both.
"""

import matplotlib.pyplot as plt
import numpy as np

import pm_dhj

grid = pm_dhj.Grid(
    y=[0.01],
    z=[0.15],
    rx=np.radians(np.linspace(-40, 40, 33)),
    ry=np.radians(np.linspace(-40, 40, 33)),
)
result = pm_dhj.sweep(grid=grid, units=("m", "mm"), engine="analytic", progress=False)
rx, ry = np.degrees(grid.rx), np.degrees(grid.ry)

fig, axes = plt.subplots(2, 2, figsize=(9, 7.5), layout="constrained")
for col, unit in enumerate(("m", "mm")):
    for row, name in enumerate(("cond_G", "cond_Jdh")):
        values = np.log10(result.data[unit][name][0, 0])
        mesh = axes[row, col].pcolormesh(ry, rx, values, shading="nearest")
        axes[row, col].set_title(f"log10 {name}, lengths in {unit}")
        axes[row, col].set_xlabel("ry (deg)")
        axes[row, col].set_ylabel("rx (deg)")
        fig.colorbar(mesh, ax=axes[row, col])

ok = result.valid("m") & result.valid("mm")
ratio = result.data["mm"]["cond_Jdh"][ok] / result.data["m"]["cond_Jdh"][ok]
g_ratio = result.data["mm"]["cond_G"][ok] / result.data["m"]["cond_G"][ok]
print(f"cond(J_dh) mm / m: {ratio.min():.12f} .. {ratio.max():.12f}")
print(f"cond(G)    mm / m: {g_ratio.min():.3g} .. {g_ratio.max():.3g}")
