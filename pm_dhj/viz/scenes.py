"""Views stage, scenes: what ``pm-dhj show`` and ``sweep --meshcat`` draw, built from results.

Each function returns ``(builder, legend)``: ``builder(window)`` draws into a meshcat window
(a live server's or a :class:`~pm_dhj.viz.viewer.RecordingWindow` for a page) and ``legend``
is the HTML overlay. Lengths are SI: the views draw the SI model.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.conventions import POSE_COORDS, euler_xyz_to_matrix
from pm_dhj.core.errors import InputError
from pm_dhj.dhj.arm import evaluate_arm
from pm_dhj.dhj.evaluate import evaluate, query
from pm_dhj.viz.viewer import ColorScale, draw_arm, draw_pose, draw_sweep, legend_html

if TYPE_CHECKING:  # annotations only
    pass


def parse_cond_range(cond_range: Any) -> Any:
    """``"LOW:HIGH"`` -> :class:`ColorScale` (log scale, 0 < LOW < HIGH)."""
    try:
        low, high = (float(v) for v in str(cond_range).split(":"))
    except ValueError:
        raise InputError(f"cond_range={cond_range!r}: not LOW:HIGH", param="cond_range") from None
    if not (0 < low < high and np.isfinite(high)):
        raise InputError(
            f"cond_range={cond_range!r}: need 0 < LOW < HIGH < inf", param="cond_range"
        )
    return ColorScale(low, high)


COLOR_BY = ("cond", "lti")
"""What the platform's colour shows: ``cond`` = cond(J_dh); ``lti`` = the local transmission
index, drawn as 1/LTI on the same log scale (1: perfect transmission, large: near a
singularity)."""


def coloured_value(cond: Any, lti: Any, color_by: str) -> Any:
    """The value drawn on the colour scale and its title."""
    if color_by == "lti":
        with np.errstate(divide="ignore", invalid="ignore"):
            return 1.0 / np.asarray(lti, dtype=float), "1/LTI (transmission)"
    return np.asarray(cond, dtype=float), "cond(J_dh)"


def _configuration(ev: Any) -> Any:
    """The joint configuration of the first pose (the URDF engine's, which draws it)."""
    configurations = ev.state.configurations
    assert configurations is not None  # a drawable engine gives its configurations
    return configurations[0]


def pose_scene(
    clm: Any,
    pose: NDArray[Any],
    selection: Any = None,
    scale: Any = None,
    label: str = "",
    color_by: str = "cond",
) -> Any:
    """The mechanism at one pose (6,) (SI), platform coloured by its ``cond(J_dh)`` (or by
    ``1/LTI``: ``color_by="lti"``).

    Returns ``(builder, legend, cond, status)``.
    """
    scale = scale or ColorScale()
    ev = evaluate(clm, np.asarray(pose, float)[None], selection)
    ev.require_reachable()
    value, title = coloured_value(ev.cond_Jdh[0], ev.lti[0], color_by)
    cond, status = float(value), str(ev.status[0])
    legend = legend_html(scale, title, cond, status, f"pose {label}; selection {ev.selection.spec}")
    q = _configuration(ev)
    return (lambda window: draw_pose(clm, window, q, cond, status, scale)), legend, cond, status


def actuated_scene(
    clm: Any,
    q_actuated: NDArray[Any],
    selection: Any = None,
    scale: Any = None,
    label: str = "",
    color_by: str = "cond",
) -> Any:
    """The mechanism at actuated joint values ``q_actuated`` (f,) (the forward closure's
    configuration), platform coloured by its ``cond(J_dh)``: also for ``motion: joints``.

    Returns ``(builder, legend, cond, status)``.
    """
    scale = scale or ColorScale()
    result = query(clm, actuated=q_actuated, selection=selection, allow_singular=True)
    q = clm.configuration_at_actuators(q_actuated)
    lti = np.nan if result.lti is None else result.lti
    value, title = coloured_value(result.cond_Jdh, lti, color_by)
    cond, status = float(value), str(result.status)
    legend = legend_html(scale, title, cond, status, f"q = {label}; selection {result.selection}")
    return (lambda window: draw_pose(clm, window, q, cond, status, scale)), legend, cond, status


def arm_scene(
    arm: Any, q: NDArray[Any], selection: Any = None, scale: Any = None, label: str = ""
) -> Any:
    """A serial arm at joint values ``q`` (n,), its points coloured by ``cond(J_dh)``.

    Returns ``(builder, legend, cond, status)``.
    """
    scale = scale or ColorScale()
    ev = evaluate_arm(arm, np.asarray(q, float)[None], selection, allow_singular=True)
    cond, status = float(ev.cond_Jdh[0]), str(ev.status[0])
    legend = legend_html(
        scale,
        "cond(J_dh)",
        cond,
        status,
        f"{arm.source} at q = {label}; frame {arm.frame}; selection {ev.selection.spec}; "
        f"cond(J) {ev.cond_G[0]:.4g} in {arm.length_unit}",
    )
    q_si = _configuration(ev)
    return (lambda window: draw_arm(arm, window, q_si, cond, status, scale)), legend, cond, status


def sweep_frames(result: Any, max_frames: int) -> Any:
    """Grid indices and SI poses (k, 6) of the animation: a map of the grid (its last two
    axes, in serpentine order) at one layer (second axis) and the first value of the
    outermost axis, at most ``max_frames`` of them. The layer is the middle one, unless
    another holds more regular (``ok``) poses: the paper's grid on a mechanism whose home is
    higher than 150 mm reaches nothing at its middle layer.

    Whatever coordinates the grid drives (``y, z, rx, ry`` by default; ``z, rz, x, y`` for a
    planar mechanism): the axes are taken by position, never by name.
    """
    g = result.grid
    _, n_layer, n_row, n_col = g.shape
    layer = n_layer // 2
    ok = np.asarray(result.data[result.units[0]]["status"])[0] == "ok"
    per_layer = ok.reshape(n_layer, -1).sum(axis=1)
    if per_layer[layer] < per_layer.max():
        layer = int(np.argmax(per_layer))
    order = [
        (a, b)
        for a in range(n_row)
        for b in (range(n_col) if a % 2 == 0 else reversed(range(n_col)))
    ]
    step = max(1, int(np.ceil(len(order) / max_frames)))
    picked = order[::step]
    grid_poses = g.poses()
    poses = np.array([grid_poses[0, layer, a, b] for a, b in picked])
    return [(0, layer, a, b) for a, b in picked], poses


def _layer_label(grid: Any, layer_pose: NDArray[Any]) -> str:
    """``z = 150 mm`` / ``rz = 0 deg``: the animated layer, named by the coordinate it drives."""
    coord = grid.coords[1]
    value = float(layer_pose[POSE_COORDS.index(coord)])
    if coord.startswith("r"):
        return f"{coord} = {np.degrees(value):g} deg"
    return f"{coord} = {value * 1000:g} mm"


def visited_points(result: Any, unit: str, arm: Any = 0.3, color_by: str = "cond") -> Any:
    """One point per visited pose: the platform normal's tip ``arm`` m above the centre (SI),
    with that pose's coloured value (:func:`coloured_value`) and status, over the grid."""
    poses = result.grid.poses()
    rot = euler_xyz_to_matrix(poses[..., 3], poses[..., 4], poses[..., 5])
    points = poses[..., :3] + arm * rot[..., :, 2]
    d = result.data[unit]
    value, _ = coloured_value(d["cond_Jdh"], d["lti"], color_by)
    return points.reshape(-1, 3), value.reshape(-1), d["status"].reshape(-1)


def sweep_scene(result: Any, clm: Any, max_frames: int = 300, color_by: str = "cond") -> Any:
    """An animation through the sweep's middle slice plus the cloud of every visited pose.

    ``clm`` is the loaded SI model the sweep ran on. Returns ``(builder, legend)``; an
    InputError where no pose of the animated slice is reachable.
    """
    indices, poses = sweep_frames(result, max_frames)
    state = clm.evaluate(poses)
    if not state.reachable.any():
        raise InputError("sweep scene: no pose of the animated slice is reachable; nothing to draw")
    unit = result.units[0]
    d = result.data[unit]
    values, title = coloured_value(d["cond_Jdh"], d["lti"], color_by)
    conds = np.array([values[i] for i in indices])
    statuses = [str(d["status"][i]) for i in indices]
    points, cloud_conds, cloud_status = visited_points(result, unit, color_by=color_by)
    scale = _cloud_scale(cloud_conds[cloud_status == "ok"])
    legend = legend_html(
        scale,
        title,
        note=(
            f"{len(poses)} animated poses ({_layer_label(result.grid, poses[0])}), "
            f"{len(points)} visited "
            "poses "
            f"as points above the platform; selection {result.selection}"
        ),
        frame_values=[c if s == "ok" else np.nan for c, s in zip(conds, statuses)],
    )
    return (
        lambda window: draw_sweep(
            clm,
            window,
            state.configurations,
            conds,
            statuses,
            points,
            cloud_conds,
            cloud_status,
            scale,
        )
    ), legend


def _cloud_scale(conds):
    """Decades around the finite condition numbers (1st to 99th percentile)."""
    finite = conds[np.isfinite(conds)]
    if not finite.size:
        return ColorScale()
    low = 10 ** np.floor(np.log10(finite.min()))
    return ColorScale(low, max(10 ** np.ceil(np.log10(np.percentile(finite, 99))), 10 * low))
