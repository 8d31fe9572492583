"""Shared test helpers: poses of the reference mechanism and an independent exponential map."""

from pathlib import Path

import numpy as np


def pose_of(y=0.0, z=0.15, rx=0.0, ry=0.0):
    return np.array([0.0, y, z, rx, ry, 0.0])


def random_poses(rng, n, y=(-0.05, 0.05), z=(0.1, 0.2), rx=(-0.8, 0.8), ry=(-0.8, 0.8)):
    """Random reachable-looking poses of the reference mechanism (x = rz = 0)."""
    poses = np.zeros((n, 6))
    for col, (lo, hi) in zip((1, 2, 3, 4), (y, z, rx, ry)):
        poses[:, col] = rng.uniform(lo, hi, n)
    return poses


def rodrigues(w):
    """Rotation matrix of the rotation vector ``w`` (an independent exponential map)."""
    angle = np.linalg.norm(w)
    if angle == 0:
        return np.eye(3)
    k = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]) / angle
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


ROOT = Path(__file__).resolve().parent.parent
"""The repository (examples/, models/, README.md)."""
DATA = ROOT / "tests" / "data"
GEPETTO = DATA / "gepetto"


_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def assert_text_close(actual, expected, rel=1e-12, abs_floor=1e-13):
    """The two texts are equal but for their numbers, which agree to ``rel`` (relative) or to
    ``abs_floor`` (a zero's round-off): generated files are compared this way, never byte for
    byte, because the last ulps of NumPy's trigonometry differ between CPUs."""
    import math
    import re

    split_a, split_b = re.split(_NUMBER, actual), re.split(_NUMBER, expected)
    assert split_a == split_b, "the texts differ outside their numbers"
    nums_a, nums_b = re.findall(_NUMBER, actual), re.findall(_NUMBER, expected)
    for k, (a, b) in enumerate(zip(nums_a, nums_b)):
        assert math.isclose(float(a), float(b), rel_tol=rel, abs_tol=abs_floor), (k, a, b)
