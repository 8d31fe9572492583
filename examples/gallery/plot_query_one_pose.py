"""
G, J_a, S and J_dh at one pose
==============================

Load the bundled closed-loop URDF (Pinocchio closes its loops) and query one pose: the solved
dependent coordinates, the actuator values, the matrices of the pipeline and the indices,
including the transmission indices and the singularity class.
"""

import numpy as np

import pm_dhj

model = pm_dhj.load("2pus-2prs")  # the URDF engine, lengths in m
result = pm_dhj.query(
    model, pose={"y": 0.0, "z": 0.15, "rx": np.radians(20), "ry": np.radians(-30)}
)
np.set_printoptions(precision=4, suppress=True)
print("solved pose (x, y, z, rx, ry, rz):", result.pose)
print("actuated joints q (m):", result.q)
print("J_dh = S V_p J_a =\n", result.Jdh)
print(f"cond(G) = {result.cond_G:.5g}   cond(J_dh) = {result.cond_Jdh:.5g}")
print(f"ITI {np.round(result.iti, 4)}  OTI {np.round(result.oti, 4)}  LTI {result.lti:.4f}")
print("status:", result.status, " singularity:", result.singularity)
