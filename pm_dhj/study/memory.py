"""Study stage, sweep memory: what a sweep's result arrays hold, estimated before it starts."""

from __future__ import annotations

from pm_dhj.dhj.enumerate import selection_candidates
from pm_dhj.engines.protocol import Engine
from pm_dhj.study.selection_study import study_bytes_per_pose

LIGHT_BYTES_PER_POSE = 5 * 8 + 2 * 8
"""Bytes a chunked sweep (``out=``) holds per pose and unit: the summary's five float columns
and two text columns (:data:`~pm_dhj.study.chunks.LIGHT`)."""


def sweep_bytes_per_pose(n_actuated: int, n_points: int, dof: int) -> int:
    """Bytes the result arrays of :func:`sweep` hold per pose and unit (:func:`_empty`): pose,
    q, singular values, ``G^T``, points, ITI, OTI, six scalars, and two object columns."""
    floats = 6 + n_actuated + dof + (n_actuated + 6 - dof) * 6 + 3 * n_points
    floats += 2 * n_actuated + 6
    return 8 * (floats + 2)


def memory_estimate(
    probe: Engine, n_poses: int, n_units: int, with_study: bool, chunked: bool = False
) -> dict:
    """Bytes a sweep of ``n_poses`` poses in ``n_units`` units holds: ``sweep`` (the result
    arrays, and the grid's poses row by row; ``chunked``: the summary's columns only) and
    ``study`` (the selection study's candidate rows and temporaries, with ``with_study``; 0
    otherwise)."""
    dof, n_act, n_points = probe.motion.dof, probe.n_actuated, len(probe.point_names)
    per_pose = n_units * sweep_bytes_per_pose(n_act, n_points, dof) + 6 * 8
    if chunked:
        per_pose = n_units * LIGHT_BYTES_PER_POSE
    out = {"sweep": n_poses * per_pose, "study": 0}
    if with_study:
        n_rows = _candidate_count(probe)
        out["study"] = n_poses * study_bytes_per_pose(n_act, n_points, dof, n_rows, n_units)
    return out


def _candidate_count(probe):
    """The selection study's candidate rows at the model's home pose (an upper bound of the
    rows it keeps); at most one per point and coordinate where the home pose cannot say."""
    try:
        points = probe.evaluate(probe.home_pose[None]).points[0]
        return len(selection_candidates(points, probe.motion)[0])
    except Exception:  # any failure: the bound of every point's every coordinate
        return 6 * len(probe.point_names)


def _gib(n):
    return f"{n / 2**30:.2f} GiB" if n >= 2**28 else f"{n / 2**20:.1f} MiB"
