"""
Local transmission index and singularity classes of the 3-UPU
=============================================================

The 3-UPU translates; its local transmission index (LTI) is unit-free and frame-free. Poses
where it vanishes are classified: ``inverse`` (an input twist reciprocal to its transmission
wrench), ``direct`` (the actuators lose control) or ``constraint`` (the constraint wrenches lose
rank).
"""

import matplotlib.pyplot as plt
import numpy as np

import pm_dhj

engine = pm_dhj.make_engine("analytic", model="3-upu")
xs = np.linspace(-0.35, 0.35, 57)
grid = pm_dhj.Grid(z=[0.4], y=[0.0], x=xs, rz=[0.0], coords=("z", "y", "x", "rz"))
poses = grid.poses().reshape(-1, 6)
ev = pm_dhj.evaluate(engine, poses)

fig, ax = plt.subplots(figsize=(7, 3.8), layout="constrained")
ax.plot(xs, ev.lti, label="LTI")
for kind, color in (("direct", "tab:red"), ("inverse", "tab:orange"), ("constraint", "tab:purple")):
    mask = ev.singularity == kind
    if mask.any():
        ax.scatter(xs[mask], np.zeros(mask.sum()), color=color, label=kind, zorder=3)
ax.set_xlabel("x (m), y = 0, z = 0.4 m")
ax.set_ylabel("local transmission index")
ax.legend()
counts = {
    str(k): int(np.sum(ev.singularity == k)) for k in ("none", "inverse", "direct", "constraint")
}
print("poses per singularity class:", counts)
