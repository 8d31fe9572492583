"""Kinematics stage, closed forms: what every closed-form engine shares.

Ring geometry, batched Newton for parasitic motion, and the
:class:`~pm_dhj.engines.protocol.Engine` interface of every closed-form model.
"""

from __future__ import annotations

from dataclasses import fields, replace
from functools import partial
from typing import Any, Callable, ClassVar, Optional, Union, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.conventions import MotionType, euler_xyz_to_matrix
from pm_dhj.core.errors import InputError, Problem
from pm_dhj.core.readonly import readonly, readonly_cached_property
from pm_dhj.core.spatial import line_wrench
from pm_dhj.core.units import length_scale
from pm_dhj.core.validate import positive_length, real_array
from pm_dhj.engines.protocol import Actuators, Capabilities, Inputs, as_inputs
from pm_dhj.kinematics.state import Actuation, ClosedFormIK, KinematicState


def _exact(values: object) -> type:
    """``object`` for an object array (dual numbers), else float."""
    return object if np.asarray(values).dtype.kind == "O" else float


def ring(radius: float, angles: NDArray[Any]) -> NDArray[Any]:
    """Points ``radius (cos a, sin a, 0)``, shape (len(angles), 3)."""
    angles = np.asarray(angles, dtype=_exact(angles))
    return radius * np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=-1)


def tangents(angles: NDArray[Any]) -> NDArray[Any]:
    """Unit tangents ``(-sin a, cos a, 0)`` of a ring, shape (len(angles), 3)."""
    angles = np.asarray(angles, dtype=_exact(angles))
    return np.stack([-np.sin(angles), np.cos(angles), np.zeros_like(angles)], axis=-1)


def platform_points(pose: NDArray[Any], local: NDArray[Any]) -> tuple[NDArray[Any], ...]:
    """``a_i = R a'_i`` (N, m, 3) and ``B_i = p + a_i`` for poses (N, 6) and platform-frame
    points ``local`` (m, 3); world axes, the model's length unit."""
    rot = euler_xyz_to_matrix(pose[:, 3], pose[:, 4], pose[:, 5])
    a = np.einsum("nij,kj->nki", rot, local)
    return a, pose[:, None, :3] + a


def solve_planar_legs(
    pose: NDArray[Any],
    local: NDArray[Any],
    tangent: NDArray[Any],
    iterations: int = 30,
    tol: float = 1e-14,
) -> NDArray[Any]:
    """Parasitic ``x, y, rz`` of a 3-leg TzRxRy mechanism whose legs stay in the radial planes:
    ``(p + R a'_i)·t_i = 0`` for i = 1..3 (batched Newton from 0; R = Rx Ry Rz).

    Returns the full poses (N, 6).
    """
    pose = np.array(pose, dtype=_exact(pose))
    pose[:, [0, 1, 5]] = 0.0
    for _ in range(iterations):
        a, b = platform_points(pose, local)
        residual = np.einsum("nki,ki->nk", b, tangent)
        if np.max(np.abs(residual)) < tol:
            break
        # d a_i / d rz = R (e_z x a'_i) = (R e_z) x a_i
        rz_axis = euler_xyz_to_matrix(pose[:, 3], pose[:, 4], pose[:, 5])[:, :, 2]
        d_rz = np.einsum("nki,ki->nk", np.cross(rz_axis[:, None, :], a), tangent)
        jac = np.stack(
            [
                np.broadcast_to(tangent[:, 0], d_rz.shape),
                np.broadcast_to(tangent[:, 1], d_rz.shape),
                d_rz,
            ],
            axis=-1,
        )
        step = np.linalg.solve(jac, -residual[..., None])[..., 0]
        pose[:, [0, 1, 5]] += step
    return pose


CRANK_ROUNDOFF = 1e-14
"""The lever of a crank (``k·((C - A) x u)``) is kept at least this many model sizes from
0: at an arm stretched exactly straight (an inverse singularity) the actuation row is then
huge instead of infinite, as round-off leaves it in another unit, so the pose is
``singular`` in every unit rather than unreachable in one."""


def nonzero_lever(lever: NDArray[Any], size: float) -> NDArray[Any]:
    """``lever`` (N, m) with its magnitude at least :data:`CRANK_ROUNDOFF` ``size``."""
    floor = CRANK_ROUNDOFF * size
    return np.where(np.abs(lever) < floor, np.where(lever < 0, -floor, floor), lever)


def actuation_force_rows(
    force: NDArray[Any], a: NDArray[Any], scale: NDArray[np.float64]
) -> NDArray[Any]:
    """``[f, a x f] / scale`` per limb (seed eq. irk): wrench rows (N, k, 6) at the platform
    centre of forces ``f`` (N, k, 3) through the points at offsets ``a`` (N, k, 3)."""
    with np.errstate(divide="ignore", invalid="ignore"):  # singular poses: marked later
        return line_wrench(force, a) / scale[..., None]


class RingLayout:
    """Base joints ``A_i = rb e_r`` and platform joints ``a'_i = ra e_r`` at the same angles
    :attr:`ring_angles` (rad): the layout of every symmetric closed form but the 6-UPS."""

    ring_angles = readonly(np.radians([0.0, 120.0, 240.0]))
    ra: float  # the subclasses' dataclass fields
    rb: float

    def base_points(self) -> NDArray[Any]:
        return ring(self.rb, self.ring_angles)

    def platform_points_local(self) -> NDArray[Any]:
        return ring(self.ra, self.ring_angles)


def batched(points: NDArray[Any], n: int) -> NDArray[Any]:
    """Fixed points (m, 3) repeated for a batch of n poses: (n, m, 3)."""
    return np.broadcast_to(points, (n,) + np.shape(points))


class AnalyticModel:
    """Closed-form engine: a frozen dataclass whose float fields are lengths (except those in
    ``_not_lengths``), all in ``length_unit``. Subclasses define ``inverse_kinematics(poses)
    -> ClosedFormIK`` and ``inverse_jacobian_t(ik) -> (N, 6, 6)``."""

    __dataclass_fields__: ClassVar[dict[str, Any]]  # every subclass is a frozen dataclass
    name: str
    length_unit: str
    n_actuated: int
    point_names: tuple[str, ...]
    default_selection: str
    motion: MotionType
    home_z: float
    ra: float
    rb: float
    _not_lengths: tuple[str, ...] = ()
    linear_actuators = True
    """Prismatic actuators (``q`` a length); False for rotary ones (``q`` an angle)."""
    stroke_fraction = 0.75
    """Linear actuators: the stroke is the home value +- this many model sizes."""
    rotary_range = np.radians(150.0)
    """Rotary actuators: the range is the home angle +- this."""
    kind = "analytic"
    continuation = False
    registry_name = ""

    def inverse_kinematics(self, pose: NDArray[np.float64]) -> ClosedFormIK:
        """The closed-form inverse kinematics of poses (N, 6) (each subclass's own)."""
        raise NotImplementedError

    def inverse_jacobian_t(self, ik: ClosedFormIK) -> NDArray[np.float64]:
        """``G^T`` (N, 6, 6) at the platform centre from :meth:`inverse_kinematics`."""
        raise NotImplementedError

    def __post_init__(self):
        """Every length a real, finite, positive number (up to 1e6), every angle real and finite:
        a bad geometry is an InputError naming the field, not a NaN later."""
        for f in fields(self):
            if f.name in self.length_fields():
                positive_length(getattr(self, f.name), f"{type(self).__name__}.{f.name}")
            elif f.name in self._not_lengths:
                real_array(getattr(self, f.name), f"{type(self).__name__}.{f.name}")
        length_scale(self.length_unit)

    @classmethod
    def length_fields(cls) -> tuple[str, ...]:
        """Names of the fields that are lengths (geometry and ``home_z``)."""
        return tuple(
            f.name
            for f in fields(cls)
            if f.type in (float, "float") and f.name not in cls._not_lengths
        )

    @classmethod
    def geometry_fields(cls) -> tuple[str, ...]:
        """The architecture lengths (``ra``, ``rb``, ``l``, ``h`` where present): what options
        and design studies may set."""
        return tuple(name for name in cls.length_fields() if name != "home_z")

    def scaled(self, factor: Union[float, int]) -> AnalyticModel:
        """The same mechanism with every length multiplied by ``factor`` (m -> mm: 1000)."""
        return replace(
            self, **{name: getattr(self, name) * factor for name in self.length_fields()}
        )

    def in_unit(self, unit: str) -> AnalyticModel:
        """The same mechanism with its lengths expressed in ``unit``."""
        factor = length_scale(unit) / length_scale(self.length_unit)
        return replace(self.scaled(factor), length_unit=unit)

    def recipe(self) -> partial:
        return partial(AnalyticModel.in_unit, self)

    @property
    def source(self) -> str:
        return self.registry_name or self.name

    @property
    def home_pose(self) -> NDArray[Any]:
        """The symmetric reference pose ``(0, 0, home_z, 0, 0, 0)`` (also the URDF's home)."""
        return readonly(np.array([0.0, 0.0, self.home_z, 0.0, 0.0, 0.0]))

    @property
    def size(self) -> float:
        return max(getattr(self, name) for name in self.geometry_fields())

    @property
    def actuator_names(self) -> tuple[str, ...]:
        """``q1 .. qn``: a closed form's actuators are numbered, in the order of ``q``."""
        return tuple(f"q{k + 1}" for k in range(self.n_actuated))

    @property
    def capabilities(self) -> Capabilities:
        """Poses; actuator values too where the subclass has forward kinematics
        (:meth:`pose_from_actuators`); ``G^T`` in closed form."""
        forward = type(self).pose_from_actuators is not AnalyticModel.pose_from_actuators
        inputs = {"poses", "actuators"} if forward else {"poses"}
        return Capabilities(inputs=frozenset(inputs), jacobian_source="closed form")

    def evaluate(
        self,
        inputs: Union[Inputs, ArrayLike],
        warm_start: Optional[NDArray[np.float64]] = None,
        progress: Optional[Callable[[int], object]] = None,
        segments: Optional[list[int]] = None,
    ) -> KinematicState:
        """Closed-form IK + ``G^T`` -> :class:`KinematicState` at :class:`Poses` (a bare
        array: poses) or :class:`Actuators` (through :meth:`pose_from_actuators`; an
        InputError where the closed form has none). ``warm_start`` and ``segments`` are not
        needed."""
        given = as_inputs(inputs, self.capabilities)
        if isinstance(given, Actuators):
            poses = np.array([self.pose_from_actuators(q) for q in given.values]).reshape(-1, 6)
        else:
            poses = np.array(given.values, dtype=float)
        ik = self.inverse_kinematics(poses)
        gt = self.inverse_jacobian_t(ik)
        gt[~ik.reachable] = np.nan
        if progress is not None:
            progress(len(ik.pose))
        limits = self.stroke_problems(ik.q, ik.reachable)
        return KinematicState(
            ik.pose,
            ik.reachable,
            ik.q,
            ik.offsets,
            gt,
            ik.problems,
            limits=limits,
            actuation=self.actuation(ik),
        )

    input_joint = "leg"
    """The actuated joint: ``"leg"`` (prismatic along ``A_i B_i``), ``"slider"`` (prismatic
    along :meth:`input_axes`) or ``"crank"`` (revolute about :meth:`input_axes` through
    ``A_i``, crank tip ``C_i`` = ``rod_start``)."""

    def input_axes(self, ik: ClosedFormIK) -> NDArray[np.float64]:
        """Unit axes (N, m, 3) of the actuated joints (sliders and cranks)."""
        raise NotImplementedError

    def actuation(self, ik: ClosedFormIK) -> Actuation:
        """:class:`~pm_dhj.kinematics.state.Actuation` of a closed-form IK."""
        n, m = ik.q.shape
        if self.input_joint == "leg":
            leg = ik.platform - ik.base
            with np.errstate(divide="ignore", invalid="ignore"):
                axis = leg / np.linalg.norm(leg, axis=-1, keepdims=True)
        else:
            axis = np.broadcast_to(self.input_axes(ik), (n, m, 3))
        crank = self.input_joint == "crank"
        # a crank's limb always has its rod start C_i (the crank tip)
        tip = cast(NDArray[Any], ik.rod_start) if crank else np.full((n, m, 3), np.nan)
        prismatic = np.full(m, not crank)
        start = ik.base if ik.rod_start is None else ik.rod_start
        rod = ik.platform - start  # the leg, or the rod from the slider or crank to B_i
        with np.errstate(divide="ignore", invalid="ignore"):
            force = rod / np.linalg.norm(rod, axis=-1, keepdims=True)
        origin = np.broadcast_to(ik.base, (n, m, 3))
        centre = (ik.platform - ik.offsets)[:, 0]  # p = B_i - a_i
        return Actuation(prismatic, axis, origin, tip, ik.offsets, force, centre)

    def actuator_limits(self) -> tuple[NDArray[Any], ...]:
        """``(lower, upper)`` (n_a,) of the actuated joints in the model's unit: the home value
        +- :attr:`stroke_fraction` model sizes (linear) or +- :attr:`rotary_range` (rotary).
        The generated URDF writes the same ``<limit>``, so both engines enforce them alike;
        the closed forms model no passive joint angle (their limits are the URDF path's)."""
        return self._strokes

    @readonly_cached_property
    def _strokes(self):
        """:meth:`actuator_limits`, computed once per model (one IK of the home pose), not in
        every :meth:`evaluate`."""
        q = self.inverse_kinematics(self.home_pose[None]).q[0]
        half = self.stroke_fraction * self.size if self.linear_actuators else self.rotary_range
        return q - half, q + half

    def stroke_problems(self, q: NDArray[Any], reachable: NDArray[Any]) -> list[str]:
        """Per pose, the first actuator outside :meth:`actuator_limits` ("" where none)."""
        lower, upper = self.actuator_limits()
        slack = 1e-9 * (self.size if self.linear_actuators else 1.0)
        bad = reachable[:, None] & ((q < lower - slack) | (q > upper + slack))
        out = [""] * len(q)
        unit = self.length_unit if self.linear_actuators else "rad"
        for i in np.flatnonzero(bad.any(axis=1)):
            k = int(np.argmax(bad[i]))
            out[i] = (
                f"limb {k + 1}: actuator q = {q[i, k]:.6g} {unit} is outside its stroke "
                f"[{lower[k]:.6g}, {upper[k]:.6g}] {unit}"
            )
        return out

    @property
    def actuated_lengths(self) -> tuple[bool, ...]:
        """Per actuator: True where ``q`` is a length."""
        return (self.linear_actuators,) * self.n_actuated

    def pose_from_actuators(self, q_actuated: ArrayLike) -> NDArray[np.float64]:
        """Forward kinematics (f,) -> pose (6,): a subclass that has it overrides this; here an
        InputError (the closed form has none)."""
        raise InputError(
            f"{self.name}: the closed form has no forward kinematics; load the URDF "
            "(generic engine) to query by actuated joints"
        )

    def limb_geometry(
        self,
        pose: NDArray[Any],
        q: NDArray[Any],
        base: NDArray[Any],
        platform: NDArray[Any],
        offsets: NDArray[Any],
        masks: list[NDArray[Any]],
        messages: list[Callable],
        rod_start: Optional[NDArray[Any]] = None,
    ) -> ClosedFormIK:
        """A :class:`ClosedFormIK` whose per-pose problems come from ``masks`` (N,) or (N, m)
        (per limb: the first failing limb is named) and ``messages(i, limb)``."""
        n = len(pose)
        problems = [Problem("")] * n
        for mask, message in zip(masks, messages):
            per_limb = np.asarray(mask).ndim == 2
            for i in np.flatnonzero(np.any(mask, axis=-1) if per_limb else mask):
                if not problems[i]:
                    limb = int(np.argmax(mask[i])) + 1 if per_limb else None
                    problems[i] = Problem(message(i, limb), limb=limb)
        reachable = np.array([not p for p in problems], dtype=bool)
        return ClosedFormIK(
            pose,
            q,
            batched(base, n) if np.ndim(base) == 2 else base,
            platform,
            offsets,
            reachable,
            problems,
            rod_start,
        )
