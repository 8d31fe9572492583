"""Formats, MJCF reader: MuJoCo files with closed loops, read by Pinocchio.

Pinocchio 4.1 parses MJCF with its constraints (``pin.buildModelAndConstraintsFromMJCF``) from
the file :func:`~pm_dhj.formats.mjcf_tree.prepared_tree` makes:
``<equality><connect>`` becomes a spherical loop (``PointAnchorConstraintModel``), ``<weld>`` a
rigid one. MuJoCo's semantics hold: a loop's anchor is given in ``body1`` and its place on
``body2`` is where that anchor is at ``qpos0`` (joints at their ``ref``), so the file must be
assembled there (:func:`placed_loops`). The task comes from this module's reading of the file:

* ``<actuator>``: every child with a ``joint=`` names an actuated joint, one on a fixed
  tendon the joint whose rate the tendon is (:func:`tendon_joint`);
* ``<equality><joint>`` with a linear ``polycoef``: a coupling row of the closure
  (:func:`read_couplings`, :class:`~pm_dhj.kinematics.coupling.JointCoupling`);
* ``<custom>`` (documented in the README)::

      <text name="pm:platform" data="platform"/>             <!-- body of the platform -->
      <text name="pm:motion" data="TyTzRxRy"/>
      <text name="pm:selection" data="y@(1,3); z@1; z@2; z@3"/>
      <numeric name="pm:point:B1" data="0.2 0 0"/>           <!-- in the platform body -->
      <numeric name="pm:home" data="0 0 0.15 0 0 0"/>        <!-- x y z rx ry rz, SI -->

The writer is :mod:`pm_dhj.formats.mjcf_write`.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Optional, Sequence, Union

import numpy as np
import pinocchio as pin
from lxml import etree
from numpy.typing import NDArray

from pm_dhj.core.errors import ModelError
from pm_dhj.core.validate import MAX_SI
from pm_dhj.formats.files import format_numbers
from pm_dhj.formats.loops import loop_constraint, unknown_frame
from pm_dhj.formats.mjcf_tree import PLACEMENT_KEYS, prepared_tree
from pm_dhj.formats.native import captured_native_stderr
from pm_dhj.formats.task_file import apply_task_keys, task_keys
from pm_dhj.kinematics.coupling import JointCoupling
from pm_dhj.mechanism.task import PointSpec, Task

if TYPE_CHECKING:  # annotations only
    from lxml.etree import _Element, _ElementTree
    from pinocchio.pinocchio_pywrap_default import (
        FrameAnchorConstraintModel,
        GeometryModel,
        Model,
        PointAnchorConstraintModel,
    )

    from pm_dhj.formats.loops import Constraint


PM = "pm:"
"""The prefix of pm_dhj's ``<custom>`` data (``pm:platform``, ``pm:point:NAME``, ...)."""

LOOP_EQUALITIES = ("connect", "weld")


@dataclass(frozen=True)
class MjcfTask:
    """What :func:`read_mjcf_spec` reads of an MJCF besides Pinocchio's model.

    Attributes
    ----------
    task : Task
        Its task: ``<actuator>`` and the ``pm:`` custom data (no task file yet).
    other_actuators : tuple of str
        The actuators that drive no joint (tendon, site, body), in words.
    names_actuated : bool
        Whether ``<custom>`` names the actuated joints (``pm:actuated``).
    couplings : list of Coupling
        Its linear joint couplings (:func:`read_couplings`).
    tree : lxml.etree._ElementTree
        The tree Pinocchio is given (:func:`~pm_dhj.formats.mjcf_tree.prepared_tree`).
    """

    task: Task
    other_actuators: tuple[str, ...]
    names_actuated: bool
    couplings: list[Coupling]
    tree: _ElementTree


def read_mjcf_spec(path: Path) -> MjcfTask:
    """The task of the MJCF at ``path`` (actuators and ``pm:`` custom data; its loops come
    from Pinocchio) and what the loader needs besides (:class:`MjcfTask`). A file with no
    ``<connect>``/``<weld>``, or whose loop names a body or site it lacks
    (:func:`~pm_dhj.formats.loops.unknown_frame`), is a ModelError."""
    tree = prepared_tree(path)
    root = tree.getroot()
    couplings = read_couplings(path, root)
    if not any(e.tag in LOOP_EQUALITIES for e in root.findall("equality/*")):
        raise ModelError(f"{path}: declares no loop closure (<equality><connect>/<weld>)")
    _check_loop_ends(path, root)
    custom = _custom(path, root)
    actuated, others = _actuated(path, root, custom, couplings)
    platform = custom.get(PM + "platform")
    points = tuple(
        PointSpec(name[len(PM + "point:") :], platform or "", _xyz(path, name, v))
        for name, v in custom.items()
        if name.startswith(PM + "point:")
    )
    home = custom.get(PM + "home")
    task = Task(
        actuated=actuated,
        platform=platform,
        points=points,
        motion=custom.get(PM + "motion"),
        selection=custom.get(PM + "selection"),
        home_pose=None if home is None else tuple(_numbers(path, PM + "home", home, 6)),
    )
    task = _custom_task_keys(path, custom, task)
    named = any(e.get("name") == PM + "actuated" for e in root.findall("custom/*"))
    return MjcfTask(task, others, named, couplings, tree)


def _loop_name(element: _Element, k: int) -> str:
    """The name of the loop of the ``<connect>`` or ``<weld>`` ``element``, the ``k``-th of
    its kind: its ``name``, else ``connect_K`` / ``weld_K``."""
    return element.get("name") or f"{element.tag}_{k + 1}"


def _check_loop_ends(path: Path, root: _Element) -> None:
    """Every ``<connect>``/``<weld>`` names bodies (or, in MuJoCo 3's site form, sites) of the
    file; else the one error of every reader (:func:`~pm_dhj.formats.loops.unknown_frame`),
    before Pinocchio (whose own message names neither the loop nor the file)."""
    bodies = {b.get("name") for b in root.iter("body") if b.get("name")} | {"world"}
    sites = {s.get("name") for s in root.iter("site") if s.get("name")}
    loops = [e for e in root.findall("equality/*") if e.tag in LOOP_EQUALITIES]
    for element in loops:
        same = [e for e in loops if e.tag == element.tag]
        name = _loop_name(element, same.index(element))
        if element.get("site1") and element.get("site2"):
            ends, known, nouns = ("site1", "site2"), sites, "site"
        else:
            ends, known, nouns = ("body1", "body2"), bodies, "body"
        for key in ends:
            given = element.get(key) or ("world" if key == "body2" else "")
            if given not in known:
                raise unknown_frame(path, name, given, known - {"world"}, nouns)


@dataclass(frozen=True)
class Coupling:
    """A linear ``<equality><joint>``: ``joint1 = c0 + c1 joint2`` (absolute joint values:
    MuJoCo's polynomial is in the offsets from ``qpos0``, folded in here)."""

    name: str
    joint1: str
    joint2: str
    c0: float
    c1: float


COUPLED_TYPES = ("hinge", "slide")


def read_couplings(path: Path, root: _Element) -> list[Coupling]:
    """The ``<equality><joint>`` couplings of the (class-resolved) MJCF, each linear: MuJoCo's
    ``q1 - q1_0 = c0 + c1 (q2 - q2_0) + c2 (q2 - q2_0)^2 + ...`` with ``c2..c4`` zero. A
    nonlinear polynomial, a coupling of one joint alone or of a joint that is no hinge or
    slide, and ``<distance>``/``<tendon>`` equalities are a ModelError in one line naming
    the equality (its name, else its joints)."""
    joints = {j.get("name"): j for j in root.iter("joint") if j.get("name")}
    out = []
    for k, e in enumerate(root.findall("equality/*")):
        if e.tag in LOOP_EQUALITIES or not isinstance(e.tag, str):
            continue
        if e.get("active", "true") == "false":
            continue
        ends = [e.get(key) for key in ("joint1", "joint2", "tendon1", "tendon2") if e.get(key)]
        what = repr(e.get("name")) if e.get("name") else "of " + " and ".join(map(repr, ends))
        where = f"{path}:{e.sourceline}: <equality><{e.tag}> {what}"
        if e.tag != "joint":
            raise ModelError(
                f"{where} couples {'tendons' if e.tag == 'tendon' else 'bodies'}; pm_dhj takes "
                "loop closures (<connect>, <weld>) and linear joint couplings only: remove it, "
                "or replace it by the linkage it stands for"
            )
        first, second = e.get("joint1"), e.get("joint2")
        if not first or not second:
            raise ModelError(f"{where} holds one joint: name it in 'locked' (a task key) instead")
        try:
            coef = [float(v) for v in (e.get("polycoef") or "0 1 0 0 0").split()]
        except ValueError:
            coef = [float("nan")]
        coef += [0.0] * (5 - len(coef))
        if len(coef) != 5 or not np.all(np.isfinite(coef)):
            raise ModelError(f"{where}: polycoef {e.get('polycoef')!r} is not 5 finite numbers")
        if any(coef[2:]):
            raise ModelError(
                f"{where} is nonlinear (polycoef {e.get('polycoef')}); pm_dhj takes linear "
                "couplings only (c0, c1; c2 = c3 = c4 = 0)"
            )
        refs = []
        for name in (first, second):
            joint = joints.get(name)
            if joint is None:
                raise ModelError(f"{where} names joint {name!r}, which the model lacks")
            if joint.get("type", "hinge") not in COUPLED_TYPES:
                raise ModelError(
                    f"{where}: joint {name!r} is {joint.get('type')}; only hinge and slide "
                    "joints are coupled"
                )
            refs.append(float(joint.get("ref") or 0.0))
        name = e.get("name") or f"{first}={second}"
        c0 = refs[0] + coef[0] - coef[1] * refs[1]
        out.append(Coupling(name, first, second, c0, coef[1]))
    return out


def _actuated(path, root, custom, couplings):
    """Joints driven by ``<actuator>`` children (file order; a fixed tendon's actuator drives
    the joint it reduces to, :func:`tendon_joint`), and, in words, the actuators that drive
    no joint (site, body, a tendon that reduces to none), for the error raised when no
    actuated joint is left or an inferred actuator cannot be taken."""
    if PM + "actuated" in custom:
        return tuple(custom[PM + "actuated"].replace(",", " ").split()), ()
    joints, others = [], []
    for e in root.findall("actuator/*"):
        if e.get("joint"):
            joints.append(e.get("joint"))
        elif e.get("tendon"):
            joint, problem = tendon_joint(path, root, e, couplings)
            if joint is not None:
                joints.append(joint)
            else:
                others.append(problem)
        elif e.get("site") or e.get("body"):
            target = next(k for k in ("site", "body") if e.get(k))
            others.append(f"{e.tag} {e.get('name') or '?'!r} drives {target} {e.get(target)!r}")
    return tuple(joints), tuple(others)


def tendon_joint(
    path: Path, root: _Element, actuator: _Element, couplings: list[Coupling]
) -> tuple[Optional[str], str]:
    """The joint whose rate is the rate of the fixed tendon ``actuator`` drives, and ``""``;
    else ``(None, reason)``.

    A fixed tendon is a length ``L = sum coef_i q_i``. With the file's linear couplings every
    joint of it is ``q_i = a_i + m_i q_k`` of one of them, ``q_k``, and ``dL = (sum coef_i
    m_i) dq_k``: where that factor is 1 (the 2F-85's ``0.5 right + 0.5 left``, the drivers
    coupled 1:1) the actuator's coordinate is ``q_k`` up to a constant, so its row of the
    actuation (``G_a``) is the combination's. A spatial tendon is a ModelError."""
    tname = actuator.get("tendon")
    label = f"{actuator.tag} {actuator.get('name') or '?'!r} drives tendon {tname!r}"
    spatial = [t for t in root.findall("tendon/spatial") if t.get("name") == tname]
    if spatial:
        raise ModelError(
            f"{path}:{actuator.sourceline}: {label}, a spatial tendon (a length through sites): "
            "pm_dhj takes fixed tendons only; name the actuated joints ('actuated')"
        )
    fixed = [t for t in root.findall("tendon/fixed") if t.get("name") == tname]
    if not fixed:
        return None, f"{label}, which no <tendon><fixed> defines"
    terms = [(j.get("joint"), float(j.get("coef") or 0.0)) for j in fixed[0].findall("joint")]
    terms = [(name, coef) for name, coef in terms if name and coef != 0.0]
    if not terms:
        return None, f"{label}, which holds no joint"
    for candidate, _ in terms:
        ratios = _ratios(candidate, couplings)
        if all(name in ratios for name, _ in terms):
            factor = sum(coef * ratios[name] for name, coef in terms)
            if abs(factor - 1.0) <= 1e-12:
                return candidate, ""
    joined = " + ".join(f"{coef:g} {name}" for name, coef in terms)
    return None, (
        f"{label} = {joined}, which the couplings do not make one joint's rate (a combination "
        "whose coefficients sum to 1 on joints coupled to one)"
    )


def _ratios(joint: str, couplings: list[Coupling]) -> dict[str, float]:
    """``dq_i / dq_joint`` of every joint the couplings tie to ``joint`` (itself: 1)."""
    out, stack = {joint: 1.0}, [joint]
    while stack:
        here = stack.pop()
        for c in couplings:
            if c.joint2 == here and c.joint1 not in out:
                out[c.joint1] = c.c1 * out[here]
                stack.append(c.joint1)
            elif c.joint1 == here and c.joint2 not in out and c.c1 != 0.0:
                out[c.joint2] = out[here] / c.c1
                stack.append(c.joint2)
    return out


def require_joint_actuators(
    path: Path, actuated: tuple[str, ...], others: tuple[str, ...], named: bool = False
) -> None:
    """A ModelError naming the actuators that drive no joint (``others``, in words) where no
    joint is ``actuated``, or, where the actuated joints are inferred from ``<actuator>`` (not
    ``named`` by the task), any actuator among them that cannot be taken (a tendon no joint's
    rate is)."""
    if others and (not actuated or not named):
        raise ModelError(
            f"{path}: an actuator drives no joint ({'; '.join(others)}); name the "
            "actuated joints with 'actuated' in a task file (<stem>.pm.yaml) or "
            "<text name='pm:actuated'>"
        )


def joint_couplings(path: Path, model: Model, couplings: list[Coupling]) -> list[JointCoupling]:
    """The couplings as constraint rows on Pinocchio's ``model``
    (:class:`~pm_dhj.kinematics.coupling.JointCoupling`)."""
    out = []
    for c in couplings:
        ids = [model.getJointId(n) if model.existJointName(n) else 0 for n in (c.joint1, c.joint2)]
        if 0 in ids or any(model.joints[j].nq != 1 for j in ids):
            raise ModelError(f"{path}: coupling {c.name!r}: Pinocchio has no 1-DoF joints for it")
        out.append(JointCoupling(model, ids[0], ids[1], c.c0, c.c1, c.name))
    return out


def _custom_task_keys(path, custom, task):
    """The task keys of ``<custom>``: ``pm:locked`` and ``pm:fixed_base`` (text),
    ``pm:closure_tolerance`` and ``pm:home_q:JOINT`` (numeric)."""
    raw = {}
    if PM + "locked" in custom:
        raw["locked"] = custom[PM + "locked"]
    if PM + "fixed_base" in custom:
        raw["fixed_base"] = custom[PM + "fixed_base"]
    if PM + "closure_tolerance" in custom:
        raw["closure_tolerance"] = custom[PM + "closure_tolerance"]
    home_q = {
        name[len(PM + "home_q:") :]: _numbers(path, name, value, len(value.split()) or 1)
        for name, value in custom.items()
        if name.startswith(PM + "home_q:")
    }
    if home_q:
        raw["home_q"] = home_q
    return apply_task_keys(task, task_keys(f"{path}: <custom>", raw), f"{path}: <custom>", path)


def _custom(path, root):
    out = {}
    for element in root.findall("custom/*"):
        name = element.get("name", "")
        if name.startswith(PM):
            out[name] = element.get("data", "")
    needs_platform = [
        k
        for k in out
        if k.startswith((PM + "point:", PM + "motion", PM + "home"))
        and not k.startswith(PM + "home_q:")
    ]
    if needs_platform and PM + "platform" not in out:
        raise ModelError(f"{path}: <custom> has pm: data but no <text name='pm:platform'>")
    return out


def _anchor(path, kind, name, text):
    """A loop's ``anchor`` (3 finite SI numbers), or a ModelError naming the equality."""
    try:
        values = np.array([float(v) for v in str(text).split()])
    except ValueError:
        values = np.zeros(0)
    if values.shape != (3,) or not np.all(np.isfinite(values)) or np.abs(values).max() > MAX_SI:
        raise ModelError(f"{path}: <{kind}> {name!r}: anchor={text!r} is not 3 finite SI numbers")
    return values


def _numbers(path, name, text, count):
    try:
        values = [float(v) for v in str(text).split()]
    except ValueError:
        values = []
    if len(values) != count or not np.all(np.isfinite(values)) or np.abs(values).max() > MAX_SI:
        raise ModelError(f"{path}: <custom> {name} = {text!r} is not {count} finite SI numbers")
    return values


def _xyz(path, name, text):
    return tuple(_numbers(path, name, text, 3))


def build_mjcf(
    path: Path, expanded: Optional[_ElementTree] = None
) -> tuple[
    Model, list[PointAnchorConstraintModel], list[FrameAnchorConstraintModel], GeometryModel
]:
    """Pinocchio's model, constraint models (its connects, then its welds: Pinocchio returns
    them in two lists) and visual model (None where it cannot be built) of the MJCF at
    ``path`` (SI), or a ModelError with Pinocchio's reason (e.g. a loop naming a missing
    body). ``expanded``: the tree with its includes followed, written to a temporary file
    for Pinocchio (which does not follow them)."""
    with tempfile.TemporaryDirectory(prefix="pm_dhj-mjcf-") as folder:
        source = Path(path)
        if expanded is not None:
            source = Path(folder) / Path(path).name
            expanded.write(str(source))
        with captured_native_stderr() as messages:
            try:
                model, points, frames = pin.buildModelAndConstraintsFromMJCF(str(source))[:3]
            except (RuntimeError, ValueError) as exc:
                model, error = None, exc
            if model is not None:
                _place_sites(Path(folder), model, expanded)
            visual = _visual(model, source) if model is not None else None
    if model is None:
        detail = next((m for m in messages if "rror" in m), "") or str(error)
        detail = " ".join(detail.split())[-300:]
        raise ModelError(f"{path}: Pinocchio cannot build the MJCF model: {detail}") from None
    return model, list(points), list(frames), visual


def _place_sites(folder: Path, model: Model, tree: Optional[_ElementTree]) -> None:
    """Every named ``<site>``'s frame placed in its body as MuJoCo places it.

    Pinocchio 4.1 places a site of a body without a joint of its own wrongly (relative to the
    body's parent body, not to the joint frame: 0.09 m off one fixed body down, a rotation
    off two down); its bodies are right. Each site's pose in its body is read by Pinocchio
    itself from a small MJCF where the site is a body's pose (same compiler angle and Euler
    sequence), then composed with the body's frame."""
    if tree is None:
        return
    root = tree.getroot()
    sites = [
        (site, body.get("name"))
        for body in root.iter("body")
        for site in body.findall("site")
        if site.get("name") and body.get("name")
    ]
    if not sites:
        return
    mini = etree.Element("mujoco")
    compiler = root.find("compiler")
    if compiler is not None:
        kept = {k: v for k, v in compiler.attrib.items() if k in ("angle", "eulerseq")}
        etree.SubElement(mini, "compiler", **kept)
    holder = etree.SubElement(etree.SubElement(mini, "worldbody"), "body", name="holder")
    etree.SubElement(holder, "joint", name="holder_joint")
    etree.SubElement(holder, "geom", type="sphere", size="0.01")
    for k, (site, _) in enumerate(sites):
        pose = {key: site.get(key) for key in PLACEMENT_KEYS if site.get(key)}
        if site.get("fromto"):
            ends = np.array([float(v) for v in site.get("fromto", "").split()][:6])
            if ends.size == 6:
                pose = {
                    "pos": format_numbers((ends[:3] + ends[3:]) / 2),
                    "zaxis": format_numbers(ends[:3] - ends[3:]),  # MuJoCo: to -> from
                }
        body = etree.SubElement(holder, "body", name=f"site_{k}", **pose)
        etree.SubElement(body, "geom", type="sphere", size="0.01")
    path = folder / "sites.xml"
    etree.ElementTree(mini).write(str(path))
    local = pin.buildModelFromMJCF(str(path))
    for k, (site, body_name) in enumerate(sites):
        in_body = local.frames[local.getFrameId(f"site_{k}", pin.FrameType.BODY)].placement
        fid = model.getFrameId(site.get("name"), pin.FrameType.OP_FRAME)
        bid = model.getFrameId(body_name, pin.FrameType.BODY)
        if fid >= len(model.frames) or bid >= len(model.frames):
            continue
        frame = model.frames[fid]
        frame.placement = model.frames[bid].placement * in_body
        frame.parentJoint = model.frames[bid].parentJoint
        model.frames[fid] = frame


def _visual(model, source):
    try:
        return pin.buildGeomFromMJCF(model, str(source), pin.GeometryType.VISUAL)
    except (RuntimeError, ValueError):
        return None


def placed_loops(
    path: Path,
    model: Model,
    tree: _ElementTree,
    made: Mapping[str, Sequence[Union[PointAnchorConstraintModel, FrameAnchorConstraintModel]]],
) -> list[Constraint]:
    """Pinocchio's ``<connect>`` and ``<weld>`` loops, each named after its equality and with
    its anchors where MuJoCo puts them; in file order, connects first.

    Pinocchio 4.1 returns the loops in an order of its own (the 2F-85's left loop first) and
    takes a loop's anchor in the frame of ``body1``'s joint rather than in ``body1``: wrong
    wherever the joint has a ``pos`` (the 2F-85's follower, whose pivot then sat on the
    anchor). Here the anchor is put in ``body1`` and its place on ``body2`` is where it is at
    ``qpos0`` (MuJoCo's rule; a weld's ``relpose``, where given, is kept as Pinocchio read it).
    """
    q0 = home_configuration(model)
    data = model.createData()
    pin.framesForwardKinematics(model, data, q0)
    out: list[Constraint] = []
    for kind in LOOP_EQUALITIES:
        pool = list(made[kind])
        elements = [e for e in tree.getroot().findall("equality/*") if e.tag == kind]
        if len(pool) != len(elements):
            raise ModelError(
                f"{path}: Pinocchio made {len(pool)} loops of the {len(elements)} <{kind}>"
            )
        for k, element in enumerate(elements):
            name = _loop_name(element, k)
            sites = element.get("site1"), element.get("site2")
            if all(sites):
                fid1, fid2 = (model.getFrameId(x or "", pin.FrameType.OP_FRAME) for x in sites)
            else:
                body1, body2 = element.get("body1"), element.get("body2") or "world"
                fid1 = model.getFrameId(body1 or "", pin.FrameType.BODY)
                fid2 = model.getFrameId(body2, pin.FrameType.BODY) if body2 != "world" else 0
            if fid1 >= len(model.frames) or fid2 >= len(model.frames):
                raise ModelError(f"{path}: <{kind}> {name!r} names a body the model lacks")
            j1, j2 = model.frames[fid1].parentJoint, model.frames[fid2].parentJoint
            match = next((cm for cm in pool if (cm.joint1_id, cm.joint2_id) == (j1, j2)), None)
            if match is None:
                raise ModelError(f"{path}: Pinocchio made no loop of <{kind}> {name!r}")
            pool.remove(match)
            match.name = name
            if kind == "weld" and element.get("relpose"):
                out.append(match)
                continue
            if all(sites):  # MuJoCo 3's site form: each side is its site, as written
                first, second = model.frames[fid1].placement, model.frames[fid2].placement
            else:
                anchor = _anchor(path, kind, name, element.get("anchor") or "0 0 0")
                at = pin.SE3(np.eye(3), anchor)
                first = model.frames[fid1].placement * at
                second = data.oMi[j2].actInv(data.oMf[fid1] * at)
            if kind == "connect":
                first = pin.SE3(match.joint1_placement.rotation, first.translation)
                second = pin.SE3(match.joint2_placement.rotation, second.translation)
            loop = "spherical" if kind == "connect" else "rigid"
            out.append(loop_constraint(path, model, name, loop, ((j1, first), (j2, second))))
    return out


def home_configuration(model: Model) -> NDArray[np.float64]:
    """``qpos0`` of an MJCF model (joints at their ``ref``, free bodies where written)."""
    states = {entry.key(): entry.data() for entry in model.referenceConfigurations}
    return np.array(states.get("qpos0", pin.neutral(model)), dtype=float)


__all__ = [
    "LOOP_EQUALITIES",
    "PM",
    "Coupling",
    "MjcfTask",
    "build_mjcf",
    "home_configuration",
    "joint_couplings",
    "placed_loops",
    "read_couplings",
    "read_mjcf_spec",
    "require_joint_actuators",
    "tendon_joint",
]
