"""Sensitivity stage, API: :func:`sensitivity`, :func:`sensitivities`, :class:`Sensitivity`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Mapping, Optional, Sequence, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import InputError, ModelError
from pm_dhj.core.readonly import readonly
from pm_dhj.dhj.api import evaluate_checked
from pm_dhj.dhj.pipeline import check_poses_at, pose_and_given, require_task, selection_of
from pm_dhj.differentiation.generated import (
    NotDifferentiable,
    generated_direction,
    is_parameter,
    parameter_is_length,
)
from pm_dhj.differentiation.loops import Direction, LoopDifferential
from pm_dhj.differentiation.parameters import LENGTH_PARAMETERS, mechanism_direction
from pm_dhj.differentiation.projection import INDICES, index_derivatives, jdh_and_derivative
from pm_dhj.differentiation.transmission import lti_derivative
from pm_dhj.engines.protocol import Engine, Poses, capabilities_of

if TYPE_CHECKING:  # annotations only
    from pm_dhj.build.closed_loop import ClosedLoopModel

JA_TOL = 1e-8
"""Relative agreement required between the differentiated ``J_a`` and the engine's."""


@dataclass(frozen=True)
class Sensitivity:
    """First derivatives of ``J_dh`` and its indices at one pose (seed eq. jdh).

    ``gradient[index][k]`` is the derivative of ``index`` with respect to ``wrt[k]``, in the
    engine's unit (per length unit for a length, per rad for an angle); ``values[index]``
    is the index itself. ``reasons[index]`` says why a derivative is NaN ("" where none).
    ``d_q`` (k, nv) is the closed configuration's tangent (Pinocchio's velocity coordinates),
    ``d_pose`` (k, 6) the derivative of every pose coordinate (the dependent ones too).
    Design parameters are differentiated at a fixed pose (the independent coordinates held),
    an actuator with the other actuators held, a pose coordinate with the other independent
    coordinates held.
    """

    wrt: tuple
    pose: NDArray[Any]
    values: Mapping[str, Any]
    gradient: Mapping[str, NDArray[Any]]
    reasons: Mapping[str, str]
    d_q: NDArray[Any]
    d_pose: NDArray[Any]
    unit: str = "m"
    status: str = "ok"
    lengths: tuple = field(default=())
    """Per ``wrt`` entry: True where the parameter is a length (its derivatives are per
    length unit and scale as 1/length)."""

    def of(self, index: str, parameter: str) -> Union[float, NDArray[np.float64]]:
        """The derivative of ``index`` with respect to ``parameter`` (an entry of ``wrt``)."""
        if index not in self.gradient:
            raise InputError(f"index: {index!r} is not one of {sorted(self.gradient)}")
        if parameter not in self.wrt:
            raise InputError(f"wrt: {parameter!r} is not one of {list(self.wrt)}")
        return self.gradient[index][self.wrt.index(parameter)]

    def as_dict(
        self, scalars_only: bool = True
    ) -> dict[str, dict[str, Union[float, None, list]]]:
        """``{index: {parameter: derivative}}`` (JSON-ready: None for NaN); only the scalar
        indices unless ``scalars_only`` is False."""
        out: dict[str, dict[str, Union[float, None, list]]] = {}
        for index, grad in self.gradient.items():
            if scalars_only and np.ndim(grad) != 1:
                continue
            out[index] = {
                p: (float(g) if np.isfinite(g) else None) if np.ndim(g) == 0 else
                np.where(np.isfinite(g), g, np.nan).tolist()
                for p, g in zip(self.wrt, grad)
            }
        return out


def _classify(clm: Any, name: str) -> tuple[str, int]:
    if name in POSE_COORDS:
        k = POSE_COORDS.index(name)
        if k not in clm.motion.independent:
            raise InputError(
                f"wrt={name!r}: a dependent coordinate of the motion {clm.motion.name}; "
                f"differentiate with respect to one of "
                f"{', '.join(POSE_COORDS[i] for i in clm.motion.independent)}",
                param="wrt",
            )
        return "pose", k
    if name in tuple(clm.actuated):
        return "actuator", list(clm.actuated).index(name)
    return "design", -1


def check_wrt(wrt: Union[str, Sequence[str], None]) -> tuple[str, ...]:
    """``wrt`` as a tuple of names (a comma-separated string, or a sequence of strings)."""
    if isinstance(wrt, str):
        wrt = [w.strip() for w in wrt.split(",") if w.strip()]
    names = tuple(wrt or ())
    if not names or not all(isinstance(n, str) and n for n in names):
        raise InputError(f"wrt={wrt!r}: give one or more parameter names", param="wrt")
    if len(set(names)) != len(names):
        raise InputError(f"wrt={','.join(names)!r}: names a parameter twice", param="wrt")
    return names


def _check_indices(indices: Optional[Sequence[str]]) -> tuple[str, ...]:
    chosen = tuple(INDICES if indices is None else indices)
    unknown = [i for i in chosen if i not in INDICES]
    if unknown:
        raise InputError(f"indices: {unknown} unknown; choose from {list(INDICES)}",
                         param="indices")
    return chosen


def _require_generic(model: Any) -> Any:
    capabilities = capabilities_of(model)
    if not capabilities.differentiable:
        raise ModelError(
            f"{model.source if isinstance(model, Engine) else model!r}: sensitivities are "
            "computed on a loaded "
            "closed-loop model (pm_dhj.load: URDF, xacro, MJCF, SDF); the closed forms' own "
            "derivatives are not implemented"
        )
    if model.motion is None or capabilities.joint_space:
        raise ModelError(f"{model.source}: no platform motion declared: no J_dh to differentiate")
    if model.n_actuated != model.motion.dof:
        raise ModelError(
            f"{model.source}: {model.n_actuated} actuators for {model.motion.dof} freedoms "
            "(redundant actuation): sensitivities are not implemented for it"
        )
    return model


def sensitivity(
    model: Union[Engine, ClosedLoopModel],
    pose: Union[ArrayLike, dict[str, float]],
    wrt: Union[str, Sequence[str]],
    indices: Optional[Sequence[str]] = None,
    selection: Optional[str] = None,
) -> Sensitivity:
    """Exact first derivatives of ``J_dh`` (seed eq. jdh) and its indices at one pose.

    Parameters
    ----------
    model : ClosedLoopModel
        A loaded closed-loop model (:func:`pm_dhj.load`).
    pose : dict or array (6,)
        The pose (as :func:`pm_dhj.query` takes it), in the model's length unit and rad.
    wrt : str or sequence of str
        Independent pose coordinates (``y``, ``rx``), actuated joints (``slider_1``), joint
        origin components (``JOINT.xyz[k]``, ``JOINT.rpy[k]``, k = 0, 1, 2) or the bundled
        2PUS-2PRS's own lengths ``ra``, ``rb``, ``l``
        (:mod:`~pm_dhj.differentiation.parameters`).
    indices : sequence of str, optional
        A subset of :data:`~pm_dhj.differentiation.projection.INDICES` (default: all).
    selection : str, optional
        The extended selection (default: the model's).

    Returns
    -------
    Sensitivity

    Raises
    ------
    InputError
        An unknown parameter or index, a dependent pose coordinate.
    UnreachablePoseError
        The loops do not close at ``pose``.
    ModelError
        A closed form, redundant actuation, a joint type that is not differentiated.
    """
    clm = _require_generic(model)
    names, chosen = check_wrt(wrt), _check_indices(indices)
    array, _ = pose_and_given(pose)
    spec = selection_of(require_task(clm), selection)
    ev = evaluate_checked(clm, Poses(check_poses_at(clm, array[None])), spec)
    ev.require_reachable()
    return _at_state(clm, ev, 0, names, chosen, spec)


def sensitivities(
    model: Union[Engine, ClosedLoopModel],
    poses: ArrayLike,
    wrt: Union[str, Sequence[str]],
    indices: Optional[Sequence[str]] = None,
    selection: Optional[str] = None,
) -> list[Sensitivity]:
    """:func:`sensitivity` at each of ``poses`` (N, 6), closed in one batch (continuation);
    an unreachable or singular pose gets NaN derivatives and its status, never an error."""
    clm = _require_generic(model)
    names, chosen = check_wrt(wrt), _check_indices(indices)
    spec = selection_of(require_task(clm), selection)
    ev = evaluate_checked(clm, Poses(check_poses_at(clm, poses)), spec)
    return [_at_state(clm, ev, i, names, chosen, spec) for i in range(len(ev.status))]


def _lengths(clm, names):
    out = []
    for name in names:
        kind, index = _classify(clm, name)
        if kind == "pose":
            out.append(index < 3)
        elif kind == "actuator":
            out.append(bool(clm.actuated_lengths[index]))
        elif is_parameter(clm, name):
            out.append(parameter_is_length(clm, name))
        else:
            out.append(".xyz[" in name or name in LENGTH_PARAMETERS)
    return tuple(out)


def _nan_record(clm, pose, names, chosen, status, why):
    k = len(names)
    grads = {i: readonly(np.full(k, np.nan)) for i in chosen}
    return Sensitivity(
        names, readonly(np.array(pose)), MappingProxyType({}), MappingProxyType(grads),
        MappingProxyType({i: why for i in chosen}), readonly(np.full((k, clm.model.nv), np.nan)),
        readonly(np.full((k, 6), np.nan)), clm.length_unit, status, _lengths(clm, names),
    )


def _at_state(clm, ev, i, names, chosen, spec):
    status = str(ev.status[i])
    pose = ev.state.pose[i]
    if status != "ok":
        why = f"pose status {status}: {ev.problems[i]}"
        return _nan_record(clm, pose, names, chosen, status, why)
    diff = LoopDifferential(clm, ev.state.configurations[i])
    ja, Q, _ = diff.forward_jacobian()
    scale = max(np.abs(ev.Ja[i]).max(), 1e-300)
    if np.abs(ja - ev.Ja[i]).max() > JA_TOL * scale * max(1.0, float(ev.cond_Jdh[i])):
        why = "the loops' J_a differs from the engine's here (its loops are not regular)"
        return _nan_record(clm, pose, names, chosen, "singular", why)
    dirs, dq, moves, bad = [], [], [], {}
    for k, name in enumerate(names):
        kind, index = _classify(clm, name)
        shifts: dict = {}
        columns = None
        xi, moved = np.zeros(6), np.zeros(clm.model.njoints)
        if kind == "design" and is_parameter(clm, name):
            try:
                xi, moved, columns, shifts = generated_direction(diff, name)
            except NotDifferentiable as exc:
                bad[k] = str(exc)
        elif kind == "design":
            own = mechanism_direction(diff, name)
            xi, moved, shifts = own if own is not None else (*diff.design_direction(name), {})
        tangent, residual = diff.tangent(kind, index, xi, moved, shifts, columns)
        if residual > 1e-6:
            bad[k] = f"{name}: the loops do not determine the closed configuration's tangent"
        dirs.append(diff.derivatives(Direction(tangent, xi, moved, shifts, columns), Q))
        dq.append(tangent)
        moves.append((xi, moved, shifts, columns))
    a = diff.points - diff.centre
    dja = np.array([d["Ja"] for d in dirs])
    da = np.array([d["a"] for d in dirs])
    jdh, djdh = jdh_and_derivative(spec, clm.motion, a, da, ja, dja)
    values, grads, reasons = index_derivatives(jdh, djdh)
    directions = [Direction(t, *design) for t, design in zip(dq, moves)]
    if "lti" in chosen:
        values["lti"], grads["lti"], why = lti_derivative(
            clm, diff, ja, dja, directions, ev.transmission, i)
        if why:
            reasons["lti"] = why
    else:
        values["lti"], grads["lti"] = float(ev.lti[i]), np.full(len(names), np.nan)
    for k, why in bad.items():
        for key in grads:
            grads[key][k] = np.nan
            reasons[key] = reasons.get(key) or why
    out_grads = {key: readonly(grads[key]) for key in chosen}
    out_values = {key: readonly(np.asarray(values[key])) if np.ndim(values[key]) else
                  float(values[key]) for key in chosen}
    return Sensitivity(
        names,
        readonly(np.array(pose)),
        MappingProxyType(out_values),
        MappingProxyType(out_grads),
        MappingProxyType({key: reasons[key] for key in chosen if key in reasons}),
        readonly(np.array(dq)),
        readonly(np.array([d["pose"] for d in dirs])),
        clm.length_unit,
        status,
        _lengths(clm, names),
    )


__all__ = ["Sensitivity", "check_wrt", "sensitivities", "sensitivity"]
