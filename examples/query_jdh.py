"""Load the bundled closed-loop URDF and query J_dh (and G, J_a, indices) at one configuration.

Run: python examples/query_jdh.py
"""

import numpy as np

import pm_dhj
from pm_dhj.model import BUNDLED_MODEL


def main():
    model = pm_dhj.load(
        BUNDLED_MODEL
    )  # lengths in metres; pm_dhj.load(..., length_unit="mm") for mm
    pose = np.array([0.0, 0.0, 0.150, np.radians(20), np.radians(-30), 0.0])  # x y z rx ry rz
    ev = pm_dhj.evaluate(model, pose[None], "y@(1,3); z@1; z@2; z@3")
    np.set_printoptions(precision=4, suppress=True)
    print("solved pose (x, rz are dependent):", ev.state.pose[0])
    print("actuated joints q:", ev.state.q[0])
    print("G^T =\n", ev.GT[0])
    print("J_a =\n", ev.Ja[0])
    print("J_dh = S V_p J_a =\n", ev.Jdh[0])
    print(f"cond(G) = {ev.cond_G[0]:.6g}, cond(J_dh) = {ev.cond_Jdh[0]:.6g}, status {ev.status[0]}")
    return ev


if __name__ == "__main__":
    main()
