"""The accuracy budget against Monte Carlo of the URDF path's own exact forward kinematics
(the loop closure at perturbed actuator values, ``close_at_actuators``), actuators only (a
design change would need the model re-generated per sample; test_accuracy.py covers those
against the written-out closed form).

The default suite runs 300 samples at 2 poses (RMS within 15 %: 3.5 standard errors); with
``PM_DHJ_LONG_TESTS=1`` 10^4 samples at 5 poses (RMS within 3 %), about a minute.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import pm_dhj
from pm_dhj.differentiation import accuracy
from pm_dhj.kinematics.closure import close_at_actuators
from tests.sensitivity.test_accuracy import POSES

LONG = os.environ.get("PM_DHJ_LONG_TESTS") == "1"
HALF = 1e-6  # 1 um on every slider


def _check(poses, samples, rms_tol):
    model = pm_dhj.load("2pus-2prs")
    budget = accuracy(model, grid=poses, resolution="1um")
    ev = pm_dhj.evaluate(model, poses)
    rng = np.random.default_rng(320)
    ratios = []
    for i in range(len(poses)):
        q0, start = ev.state.q[i], ev.state.configurations[i]
        exact = np.array([
            close_at_actuators(model, q0 + rng.uniform(-HALF, HALF, 4), start)[1]
            for _ in range(samples)]) - ev.state.pose[i]
        rms, worst = budget.pose_rms[i], budget.pose_worst[i]
        big = rms > 1e-6 * rms.max()
        mc = np.sqrt(np.mean(exact**2, axis=0))
        ratios += list(mc[big] / rms[big])
        assert np.all(np.abs(mc[big] / rms[big] - 1) < rms_tol), (i, mc / rms)
        assert np.all(np.abs(exact[:, big]).max(axis=0) <= worst[big] * (1 + 1e-3))
    return ratios


def test_urdf_path_monte_carlo_few_samples():
    _check(POSES[1:3], 300, 0.15)


@pytest.mark.skipif(not LONG, reason="long: set PM_DHJ_LONG_TESTS=1 (10^4 samples, 5 poses)")
def test_urdf_path_monte_carlo_ten_thousand_samples():
    ratios = _check(POSES, 10_000, 0.03)
    print(f"MC / linear RMS: {min(ratios):.4f}..{max(ratios):.4f}")
