"""Views stage, drawing: what is drawn, the mechanism's links at a pose, its platform, points.

Every drawing goes into a meshcat window: a live server's (:mod:`pm_dhj.viz.server`) or a
:class:`~pm_dhj.viz.page.RecordingWindow` for a page. The geometry is drawn by Pinocchio's
``MeshcatVisualizer`` from the model's visuals; the platform carries an unlit indicator disc in
the colour of ``cond(J_dh)`` (:mod:`pm_dhj.viz.colours`), a serial arm's points are spheres in
that colour, and a sweep is an animation through one slice of its grid plus a cloud of every
visited pose. The scene functions (``pose_scene``, ``sweep_scene``, ...) evaluate the results
that ``pm-dhj show`` and ``sweep --meshcat`` draw and return ``(builder, legend, ...)``:
``builder(window)`` draws, ``legend`` is the page's HTML overlay. Lengths are SI: the views draw
the SI model.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Optional, Tuple

import coal
import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from meshcat.animation import Animation
from numpy.typing import ArrayLike, NDArray
from pinocchio.visualize import MeshcatVisualizer

from pm_dhj.core.conventions import POSE_COORDS, euler_xyz_to_matrix
from pm_dhj.core.errors import InputError
from pm_dhj.dhj.arm import evaluate_arm
from pm_dhj.dhj.evaluate import evaluate, query
from pm_dhj.viz.colours import ColorScale, cloud_scale, coloured_value, rgb_int
from pm_dhj.viz.page import MeshcatWindow, legend_html
from pm_dhj.viz.server import ViewerError

if TYPE_CHECKING:  # annotations only
    from pm_dhj.dhj import Evaluation
    from pm_dhj.engines import SerialArm
    from pm_dhj.model import ClosedLoopModel
    from pm_dhj.study import Grid, SweepResult

INDICATOR = "pm_dhj/platform_indicator"

Builder = Callable[[MeshcatWindow], MeshcatVisualizer]
"""Draws a scene into a meshcat window and returns the visualizer that drew it."""
Scene = Tuple[Builder, str, float, str]  # typing.Tuple: Sphinx documents it as an alias
"""``(builder, legend, value, status)``: a one-pose scene, its legend and the coloured value."""


def _visualizer(clm: ClosedLoopModel, window: MeshcatWindow) -> MeshcatVisualizer:
    if clm.visual_model is None:
        raise ViewerError(f"{clm.path}: the model has no visual geometry to draw")
    viz = MeshcatVisualizer(clm.model, None, clm.visual_model)
    viz.initViewer(viewer=meshcat.Visualizer(window=window))
    viz.loadViewerModel(rootNodeName="pm")
    return viz


def _indicator_object(clm: ClosedLoopModel) -> mg.Cylinder:
    radius = 0.8 * float(np.max(np.linalg.norm(clm.point_offsets, axis=-1)))
    rot = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])
    disc = type("Disc", (mg.Cylinder,), {"intrinsic_transform": lambda self: rot})(0.012, radius)
    return disc


def _platform_transform(
    clm: ClosedLoopModel, data: pin.Data, lift: float = 0.008
) -> NDArray[np.float64]:
    placement = data.oMf[clm.platform_frame]
    out = placement.homogeneous.copy()
    out[:3, 3] += placement.rotation[:, 2] * lift
    return out


def _set_camera(
    vis: meshcat.Visualizer, target: tuple[float, float, float] = (0.0, 0.0, -0.15)
) -> None:
    """Look at the mechanism from above and aside; hide meshcat's grid and axes."""
    vis["/Cameras/default"].set_transform(
        np.array([[1, 0, 0, target[0]], [0, 1, 0, target[1]], [0, 0, 1, target[2]], [0, 0, 0, 1.0]])
    )
    # meshcat's camera frame is y-up: (x, y, z) here is (x, height, -y) in the world
    vis["/Cameras/default/rotated/<object>"].set_property("position", [0.9, 1.5, 0.9])
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    # a neutral background, so that no colour of the map is mistaken for the sky gradient
    vis["/Background"].set_property("top_color", [1.0, 1.0, 1.0])
    vis["/Background"].set_property("bottom_color", [0.88, 0.88, 0.88])


def platform_plate_nodes(viz: MeshcatVisualizer, clm: ClosedLoopModel) -> list[str]:
    """Viewer nodes of the platform's own plate visuals (cylinders on the platform body)."""
    joint = clm.model.frames[clm.platform_frame].parentJoint
    return [
        viz.getViewerNodeName(g, pin.GeometryType.VISUAL)
        for g in clm.visual_model.geometryObjects
        if g.parentJoint == joint and isinstance(g.geometry, coal.Cylinder)
    ]


def draw_pose(
    clm: ClosedLoopModel,
    window: MeshcatWindow,
    q: NDArray[np.float64],
    cond: float,
    status: str,
    scale: ColorScale,
) -> MeshcatVisualizer:
    """Draw the closed configuration ``q``; the platform plate (shaded) and the indicator disc
    (unlit: exactly the colour-map colour) in the colour of ``cond``."""
    viz = _visualizer(clm, window)
    viz.display(q)
    data = clm.model.createData()
    pin.framesForwardKinematics(clm.model, data, q)
    rgb = scale.rgb(cond, status)
    node = viz.viewer[INDICATOR]
    node.set_object(_indicator_object(clm), mg.MeshBasicMaterial(color=rgb_int(rgb)))
    node.set_transform(_platform_transform(clm, data))
    for plate in platform_plate_nodes(viz, clm):
        viz.viewer[plate].set_property("color", list(rgb) + [1.0])
    _set_camera(viz.viewer)
    return viz


def arm_visual_model(arm: SerialArm) -> tuple[pin.Model, pin.GeometryModel]:
    """The visual geometry of a serial arm, reduced like its kinematic model (locked joints)."""
    full = pin.buildModelFromUrdf(str(arm.urdf))
    try:
        geom = pin.buildGeomFromUrdf(
            full, str(arm.urdf), pin.GeometryType.VISUAL, package_dirs=list(arm.package_dirs)
        )
    except (RuntimeError, ValueError) as exc:
        raise ViewerError(f"{arm.source}: its meshes cannot be loaded ({exc})") from None
    locked = [j for j in range(1, full.njoints) if full.names[j] not in arm.joint_names]
    if not locked:
        return full, geom
    return pin.buildReducedModel(full, geom, locked, arm.full_reference)


def draw_arm(
    arm: SerialArm,
    window: MeshcatWindow,
    q_si: NDArray[np.float64],
    cond: float,
    status: str,
    scale: ColorScale,
    radius: Optional[float] = None,
) -> MeshcatVisualizer:
    """The arm at ``q_si`` (its SI joint values); its points as spheres (and their triangle) in
    the colour of ``cond(J_dh)``."""
    model, geom = arm_visual_model(arm)
    viz = MeshcatVisualizer(model, None, geom)
    viz.initViewer(viewer=meshcat.Visualizer(window=window))
    viz.loadViewerModel(rootNodeName="pm")
    viz.display(q_si)
    data = arm.model.createData()
    pin.framesForwardKinematics(arm.model, data, q_si)
    placement = data.oMf[arm.frame_id]
    world = placement.translation + arm.points_in_frame @ placement.rotation.T
    color = rgb_int(scale.rgb(cond, status))
    radius = radius or 0.04 * float(np.max(np.linalg.norm(arm.points_in_frame, axis=-1)))
    for name, point in zip(arm.point_names, world):
        node = viz.viewer[f"pm_dhj/points/{name}"]
        node.set_object(mg.Sphere(radius), mg.MeshBasicMaterial(color=color))
        node.set_transform(pin.SE3(np.eye(3), point).homogeneous)
    closed = np.vstack([world, world[:1]]).T.astype(np.float32)
    viz.viewer["pm_dhj/points/outline"].set_object(
        mg.Line(mg.PointsGeometry(closed), mg.LineBasicMaterial(color=color, linewidth=3))
    )
    _set_camera(viz.viewer, target=(0.0, 0.0, 0.3))
    return viz


def draw_sweep(
    clm: ClosedLoopModel,
    window: MeshcatWindow,
    configurations: NDArray[np.float64],
    conds: NDArray[np.float64],
    statuses: Sequence[str],
    cloud_points: NDArray[np.float64],
    cloud_conds: NDArray[np.float64],
    cloud_status: NDArray[np.str_],
    scale: ColorScale,
    fps: int = 10,
) -> MeshcatVisualizer:
    """An animation through ``configurations`` (platform colour = cond at that pose) and a point
    cloud of all visited poses coloured by log cond(J_dh)."""
    first = int(np.flatnonzero(np.all(np.isfinite(configurations), axis=1))[0])
    viz = draw_pose(clm, window, configurations[first], conds[first], statuses[first], scale)
    real = viz.viewer
    anim = Animation(default_framerate=fps)
    data = clm.model.createData()
    painted = [INDICATOR] + platform_plate_nodes(viz, clm)
    for frame, (q, cond, status) in enumerate(zip(configurations, conds, statuses)):
        if not np.all(np.isfinite(q)):
            continue
        viz.viewer = anim.at_frame(real, frame)
        viz.display(q)
        pin.framesForwardKinematics(clm.model, data, q)
        viz.viewer[INDICATOR].set_transform(_platform_transform(clm, data))
        for node in painted:
            viz.viewer[node]["<object>"].set_property(
                "material.color", "color", list(scale.rgb(cond, status))
            )
    viz.viewer = real
    colors = np.array([scale.rgb(c, s) for c, s in zip(cloud_conds, cloud_status)]).T
    real["pm_dhj/visited_poses"].set_object(
        mg.PointCloud(np.asarray(cloud_points).T, colors, size=0.012)
    )
    real.set_animation(anim, play=True, repetitions=1000)
    return viz


def _configuration(ev: Evaluation) -> NDArray[np.float64]:
    """The joint configuration of the first pose (the URDF engine's, which draws it)."""
    configurations = ev.state.configurations
    assert configurations is not None  # a drawable engine gives its configurations
    return configurations[0]


def pose_scene(
    clm: ClosedLoopModel,
    pose: ArrayLike,
    selection: Optional[str] = None,
    scale: Optional[ColorScale] = None,
    label: str = "",
    color_by: str = "cond",
) -> Scene:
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
    clm: ClosedLoopModel,
    q_actuated: NDArray[np.float64],
    selection: Optional[str] = None,
    scale: Optional[ColorScale] = None,
    label: str = "",
    color_by: str = "cond",
) -> Scene:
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
    arm: SerialArm,
    q: ArrayLike,
    selection: Optional[str] = None,
    scale: Optional[ColorScale] = None,
    label: str = "",
) -> Scene:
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


def sweep_frames(
    result: SweepResult, max_frames: int
) -> tuple[list[tuple[int, int, int, int]], NDArray[np.float64]]:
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


def _layer_label(grid: Grid, layer_pose: NDArray[np.float64]) -> str:
    """``z = 150 mm`` / ``rz = 0 deg``: the animated layer, named by the coordinate it drives."""
    coord = grid.coords[1]
    value = float(layer_pose[POSE_COORDS.index(coord)])
    if coord.startswith("r"):
        return f"{coord} = {np.degrees(value):g} deg"
    return f"{coord} = {value * 1000:g} mm"


def visited_points(
    result: SweepResult, unit: str, arm: float = 0.3, color_by: str = "cond"
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.str_]]:
    """One point per visited pose: the platform normal's tip ``arm`` m above the centre (SI),
    with that pose's coloured value (:func:`coloured_value`) and status, over the grid."""
    poses = result.grid.poses()
    rot = euler_xyz_to_matrix(poses[..., 3], poses[..., 4], poses[..., 5])
    points = poses[..., :3] + arm * rot[..., :, 2]
    d = result.data[unit]
    value, _ = coloured_value(d["cond_Jdh"], d["lti"], color_by)
    return points.reshape(-1, 3), value.reshape(-1), d["status"].reshape(-1)


def sweep_scene(
    result: SweepResult, clm: ClosedLoopModel, max_frames: int = 300, color_by: str = "cond"
) -> tuple[Builder, str]:
    """An animation through the sweep's middle slice plus the cloud of every visited pose.

    ``clm`` is the loaded SI model the sweep ran on. Returns ``(builder, legend)``; an
    InputError where no pose of the animated slice is reachable.
    """
    indices, poses = sweep_frames(result, max_frames)
    state = clm.evaluate(poses)
    if not state.reachable.any():
        raise InputError("sweep scene: no pose of the animated slice is reachable; nothing to draw")
    configurations = state.configurations
    assert configurations is not None  # the URDF engine gives its configurations
    unit = result.units[0]
    d = result.data[unit]
    values, title = coloured_value(d["cond_Jdh"], d["lti"], color_by)
    conds = np.array([values[i] for i in indices])
    statuses = [str(d["status"][i]) for i in indices]
    points, cloud_conds, cloud_status = visited_points(result, unit, color_by=color_by)
    scale = cloud_scale(cloud_conds[cloud_status == "ok"])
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
            configurations,
            conds,
            statuses,
            points,
            cloud_conds,
            cloud_status,
            scale,
        )
    ), legend
