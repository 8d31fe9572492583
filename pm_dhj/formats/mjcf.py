"""Model stage, MJCF: MuJoCo files with closed loops, read by Pinocchio; and the bundled copy.

Pinocchio 4.1 parses MJCF with its constraints (``pin.buildModelAndConstraintsFromMJCF``):
``<equality><connect>`` becomes a spherical loop (``PointAnchorConstraintModel``), ``<weld>`` a
rigid one. MuJoCo's semantics hold: a loop's anchor is given in ``body1`` and its place on
``body2`` is where that anchor is at ``qpos0`` (joints at their ``ref``), so the file must be
assembled there. The rest of the task comes from this module's reading of the file:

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

:func:`mjcf_text` writes a loaded closed-loop URDF as such a file (``pm-dhj model --format
mjcf``), every body placed at the home configuration and every joint's ``ref`` its home value.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional

import numpy as np
import pinocchio as pin
from lxml import etree
from numpy.typing import NDArray

from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import ModelError
from pm_dhj.core.validate import MAX_SI
from pm_dhj.formats.native import captured_native_stderr
from pm_dhj.formats.task_file import apply_task_keys, task_keys, with_task_sidecar
from pm_dhj.formats.urdf_loops import (
    ClosedLoopSpec,
    PointSpec,
    format_numbers,
    read_spec,
    read_urdf_tree,
)
from pm_dhj.formats.urdf_tree import read_standard_part
from pm_dhj.kinematics.coupling import JointCoupling

if TYPE_CHECKING:  # annotations only
    from lxml.etree import _ElementTree
    from pinocchio.pinocchio_pywrap_default import GeometryModel, Model, PointAnchorConstraintModel

    from pm_dhj.build.closed_loop import ClosedLoopModel


PM = "pm:"


def is_mjcf(path: Path) -> bool:
    """True for an ``.xml`` file whose root element is ``<mujoco>``."""
    path = Path(path)
    if path.suffix != ".xml" or not path.exists():
        return False
    try:
        for _, element in etree.iterparse(str(path), events=("start",)):
            return element.tag == "mujoco"
    except etree.XMLSyntaxError:
        return False
    return False


MAX_INCLUDE_DEPTH = 16


def expanded_tree(path: Path) -> tuple[_ElementTree, bool]:
    """The MJCF at ``path`` as an lxml tree with every ``<include file=...>`` replaced by the
    included file's elements (MuJoCo resolves them against the main file's folder), and
    whether there was any. A missing or circular include is a ModelError naming it."""
    tree = read_urdf_tree(path)
    root = tree.getroot()
    if root.tag != "mujoco":
        raise ModelError(f"{path}: root element is <{root.tag}>, not <mujoco>")
    found = _expand(path, Path(path).parent, root, [Path(path).resolve()])
    return tree, found


def prepared_tree(path: Path) -> _ElementTree:
    """The MJCF at ``path`` as Pinocchio is given it: includes followed
    (:func:`expanded_tree`), every ``<default>`` class resolved onto the elements that use it
    (:func:`resolve_defaults`) and the compiler's asset folders made absolute (the copy is
    written elsewhere)."""
    tree, _ = expanded_tree(path)
    root = tree.getroot()
    resolve_defaults(path, root)
    _one_root(root)
    _absolute_dirs(Path(path).parent, root)
    return tree


JOINT_TAGS = ("joint", "freejoint")
PLACEMENT_KEYS = ("pos", *("quat", "axisangle", "euler", "xyaxes", "zaxis"))


def _one_root(root: Any) -> None:
    """Pinocchio 4.1 reads only the first body of ``<worldbody>`` and places a root body
    without a joint at the origin whatever its ``pos`` (issue 29: the 2F-85's mount, 7 mm
    off). Where that would change the tree, the world's children are put in one fixed body
    ``world`` at the origin (MuJoCo's name for the world body, which no body of a file can
    take), so that every root is read and placed as MuJoCo places it."""
    for world in root.findall("worldbody"):
        bodies = world.findall("body")
        if not bodies:
            continue
        first = bodies[0]
        placed = any(first.get(key) for key in PLACEMENT_KEYS) and not any(
            first.find(tag) is not None for tag in JOINT_TAGS
        )
        if len(bodies) == 1 and not placed:
            continue
        wrapper = etree.Element("body", name="world")
        for child in list(world):
            wrapper.append(child)
        world.append(wrapper)


def _expand(path, folder, element, stack):
    found = False
    for include in list(element.iter("include")):
        name = include.get("file")
        target = (folder / name).resolve() if name else None
        if target is None or not target.is_file():
            raise ModelError(f"{path}:{include.sourceline}: <include file={name!r}>: no such file")
        if target in stack or len(stack) > MAX_INCLUDE_DEPTH:
            raise ModelError(f"{path}: <include file={name!r}> includes itself")
        sub = read_urdf_tree(target).getroot()
        _expand(target, folder, sub, [*stack, target])
        parent = include.getparent()
        index = parent.index(include)
        parent.remove(include)
        for k, child in enumerate(list(sub)):
            parent.insert(index + k, child)
        found = True
    return found


def _absolute_dirs(folder, root):
    """``<compiler meshdir/texturedir/assetdir>`` made absolute, so the expanded copy (written
    elsewhere) finds the same files. The compiler is put first: Pinocchio 4.1 reads the
    elements in order, and an ``<asset>`` read before it took its files from the copy's
    folder (no mesh was found, so no MJCF with relative meshes had a visual model)."""
    compiler = root.find("compiler")
    if compiler is None:
        compiler = etree.Element("compiler")
    root.insert(0, compiler)
    for key in ("meshdir", "texturedir", "assetdir"):
        value = compiler.get(key)
        compiler.set(key, str((folder / value).resolve()) if value else str(folder.resolve()))


BODY_DEFAULTED = ("joint", "geom", "site", "camera", "light")
"""Elements of a ``<body>`` that take a ``<default>`` class (MuJoCo's ``class``/``childclass``)."""
ASSET_DEFAULTED = ("mesh", "material")
ORIENTATION = ("quat", "axisangle", "euler", "xyaxes", "zaxis")
"""MJCF's alternative orientation attributes: an element that gives one takes none from a class."""
UNREAD_BODY_ELEMENTS = ("frame", "replicate", "attach", "composite", "flexcomp")
"""``<worldbody>`` elements Pinocchio 4.1's MJCF reader does not place bodies by: refused."""


def resolve_defaults(path: Path, root: Any) -> None:
    """Write every attribute an element inherits from a ``<default>`` class onto the element,
    then remove the classes (``<default>``, ``class``, ``childclass``), as MuJoCo reads them:
    nested defaults inherit their parent's attributes, an element takes its own ``class``,
    else the nearest enclosing body's ``childclass``, else ``main``.

    Pinocchio 4.1's MJCF reader drops some inherited attributes (a joint ``pos`` given by a
    class: issue 29, item 8), so it is given a file without classes. A class that is not
    defined, a duplicate class and a ``<frame>`` (or ``<replicate>``, ``<attach>``,
    ``<composite>``), which it does not read, are a ModelError naming the element."""
    classes: dict[str, dict[str, dict[str, str]]] = {"main": {}}
    for top in root.findall("default"):
        stack = [(top, "main", classes["main"])]
        while stack:
            node, name, inherited = stack.pop()
            own = {tag: dict(attrs) for tag, attrs in inherited.items()}
            for child in node:
                if isinstance(child.tag, str) and child.tag != "default":
                    own[child.tag] = {**own.get(child.tag, {}), **dict(child.attrib)}
            classes[name] = own
            for child in node:
                if child.tag != "default":
                    continue
                sub = child.get("class")
                if not sub or sub in classes:
                    raise ModelError(
                        f"{path}:{child.sourceline}: <default class={sub!r}> is "
                        + ("defined twice" if sub else "nested without a class name")
                    )
                stack.append((child, sub, own))

    def apply(element, inherited):
        name = element.get("class") or inherited
        if name not in classes:
            raise ModelError(
                f"{path}:{element.sourceline}: <{element.tag} "
                f"{element.get('name') or ''!s}> uses class {name!r}, which no <default> defines"
            )
        given = set(element.attrib)
        oriented = bool(given & set(ORIENTATION)) or "fromto" in given
        for key, value in classes[name].get(element.tag, {}).items():
            if key in given or key == "class" or (key in ORIENTATION and oriented):
                continue
            if key == "pos" and "fromto" in given:
                continue
            element.set(key, value)

    for asset in root.findall("asset"):
        for element in asset:
            if element.tag in ASSET_DEFAULTED:
                apply(element, "main")
    bodies: list[tuple[Any, str]] = [(world, "main") for world in root.findall("worldbody")]
    while bodies:
        body, current = bodies.pop()
        for child in body:
            if child.tag in BODY_DEFAULTED:
                apply(child, current)
            elif child.tag == "body":
                bodies.append((child, child.get("childclass") or current))
            elif child.tag in UNREAD_BODY_ELEMENTS:
                raise ModelError(
                    f"{path}:{child.sourceline}: <{child.tag}> in the body tree: Pinocchio's "
                    "MJCF reader does not place bodies by it; write its bodies without it"
                )
    for element in root.iter():
        if isinstance(element.tag, str):
            element.attrib.pop("class", None)
            element.attrib.pop("childclass", None)
    for top in root.findall("default"):
        root.remove(top)


LOOP_EQUALITIES = ("connect", "weld")


def read_mjcf_spec(path: Path) -> tuple[ClosedLoopSpec, dict[str, list[str]], Any]:
    """The task of an MJCF (actuators and ``pm:`` custom data) as a ClosedLoopSpec (its loops
    come from Pinocchio), the names of its ``<connect>`` and of its ``<weld>`` loops (each in
    file order), and of its linear joint couplings (``names["joint"]``: :class:`Coupling`),
    and the tree Pinocchio is given (:func:`prepared_tree`)."""
    tree = prepared_tree(path)
    root = tree.getroot()
    couplings = read_couplings(path, root)
    names: dict[str, list[str]] = {kind: [] for kind in LOOP_EQUALITIES}
    for k, e in enumerate(root.findall("equality/*")):
        if e.tag in LOOP_EQUALITIES:
            names[e.tag].append(e.get("name") or f"{e.tag}_{k + 1}")
    if not any(names.values()):
        raise ModelError(f"{path}: declares no loop closure (<equality><connect>/<weld>)")
    names["joint"] = couplings  # type: ignore[assignment]
    custom = _custom(path, root)
    actuated, others = _actuated(path, root, custom, couplings)
    points = tuple(
        PointSpec(name[len(PM + "point:") :], custom.get(PM + "platform"), _xyz(path, name, v))
        for name, v in custom.items()
        if name.startswith(PM + "point:")
    )
    home = custom.get(PM + "home")
    spec = ClosedLoopSpec(
        source=str(path),
        loops=(),
        actuated=actuated,
        other_actuators=others,
        platform=custom.get(PM + "platform"),
        motion=custom.get(PM + "motion"),
        points=points,
        selection=custom.get(PM + "selection"),
        home_pose=None
        if home is None
        else dict(zip(POSE_COORDS, _numbers(path, PM + "home", home, 6))),
    )
    spec = _custom_task_keys(path, custom, spec)
    return spec, names, tree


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


def read_couplings(path: Path, root: Any) -> list[Coupling]:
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
            raise ModelError(
                f"{where} holds one joint: name it in 'locked' (a task key) instead"
            )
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
    path: Path, root: Any, actuator: Any, couplings: list[Coupling]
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


def require_joint_actuators(path: Path, spec: Any, named: bool = False) -> None:
    """A ModelError naming the actuators that drive no joint where no joint is actuated, or,
    where the actuated joints are inferred from ``<actuator>`` (not ``named`` by the task),
    any actuator among them that cannot be taken (a tendon no joint's rate is)."""
    if spec.other_actuators and (not spec.actuated or not named):
        raise ModelError(
            f"{path}: an actuator drives no joint ({'; '.join(spec.other_actuators)}); name the "
            "actuated joints with 'actuated' in a task file (<stem>.pm.yaml) or "
            "<text name='pm:actuated'>"
        )


def names_actuated(tree: Any) -> bool:
    """Whether the MJCF's ``<custom>`` names the actuated joints (``pm:actuated``)."""
    return any(e.get("name") == PM + "actuated" for e in tree.getroot().findall("custom/*"))


def joint_couplings(path: Path, model: Any, couplings: list[Coupling]) -> list[Any]:
    """The couplings as constraint rows on Pinocchio's ``model``
    (:class:`~pm_dhj.kinematics.coupling.JointCoupling`)."""
    out = []
    for c in couplings:
        ids = [model.getJointId(n) if model.existJointName(n) else 0 for n in (c.joint1, c.joint2)]
        if 0 in ids or any(model.joints[j].nq != 1 for j in ids):
            raise ModelError(f"{path}: coupling {c.name!r}: Pinocchio has no 1-DoF joints for it")
        out.append(JointCoupling(model, ids[0], ids[1], c.c0, c.c1, c.name))
    return out


def _custom_task_keys(path, custom, spec):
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
    return apply_task_keys(spec, task_keys(f"{path}: <custom>", raw), f"{path}: <custom>", path)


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
    path: Path, expanded: Any = None
) -> tuple[Model, list[PointAnchorConstraintModel], list[Any], GeometryModel]:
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


def _place_sites(folder: Path, model: Any, tree: Any) -> None:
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


def placed_loops(path: Path, model: Any, tree: Any, made: dict[str, list[Any]]) -> list[Any]:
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
    out = []
    for kind in LOOP_EQUALITIES:
        pool = list(made[kind])
        elements = [e for e in tree.getroot().findall("equality/*") if e.tag == kind]
        if len(pool) != len(elements):
            raise ModelError(
                f"{path}: Pinocchio made {len(pool)} loops of the {len(elements)} <{kind}>"
            )
        for k, element in enumerate(elements):
            name = element.get("name") or f"{kind}_{k + 1}"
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
            ctor = type(match)
            cm = ctor(model, j1, first, j2, second)
            cm.name = name
            out.append(cm)
    return out


def home_configuration(model: Any) -> NDArray[Any]:
    """``qpos0`` of an MJCF model (joints at their ``ref``, free bodies where written)."""
    states = {entry.key(): entry.data() for entry in model.referenceConfigurations}
    return np.array(states.get("qpos0", pin.neutral(model)), dtype=float)


# --- writing ---------------------------------------------------------------------------------


def _quat(rotation):
    x, y, z, w = pin.Quaternion(np.asarray(rotation)).coeffs()
    return format_numbers((w, x, y, z))


def mjcf_text(clm: ClosedLoopModel) -> str:
    """The MJCF of a loaded (SI) closed-loop URDF model with spherical loops.

    Bodies are nested like the URDF's links and placed at the home configuration; hinge and
    slide joints get ``ref`` = their home value, so ``qpos0`` is the home and MuJoCo's (and
    Pinocchio's) loop anchors match the URDF's. Raises ModelError for what MJCF cannot take
    here (rigid loops, joints other than revolute, prismatic, fixed and floating).
    """
    urdf, _ = read_standard_part(clm.path, read_urdf_tree(clm.path))
    spec = with_task_sidecar(
        clm.path, read_spec(clm.path, read_urdf_tree(clm.path)), clm.origin.task_file
    )
    root = etree.Element("mujoco", model=clm.name)
    etree.SubElement(root, "compiler", angle="radian", autolimits="true")
    world = etree.SubElement(root, "worldbody")
    children: dict = {}
    for joint in urdf.robot.joints:
        children.setdefault(joint.parent, []).append(joint)
    base = _root_link(clm, urdf)
    _body(world, urdf, clm, base, np.eye(4), None, children)
    _equality(root, clm, spec)
    actuators = etree.SubElement(root, "actuator")
    for name in clm.actuated:
        etree.SubElement(actuators, "position", name=f"act_{name}", joint=name)
    _custom_data(root, clm, spec)
    return etree.tostring(root, pretty_print=True, encoding="unicode")


def _root_link(clm, urdf):
    childs = {j.child for j in urdf.robot.joints}
    roots = [link.name for link in urdf.robot.links if link.name not in childs]
    if len(roots) != 1:
        raise ModelError(f"{clm.path}: the tree has {len(roots)} roots ({', '.join(roots)})")
    return roots[0]


def _joint_motion(clm, joint):
    """The joint's own motion at the home configuration, as a 4x4 matrix."""
    if joint.type == "fixed":
        return np.eye(4)
    jid = clm.model.getJointId(joint.name)
    q = clm.q_home[clm.model.joints[jid].idx_q]
    axis = np.asarray(joint.axis if joint.axis is not None else (1.0, 0, 0), dtype=float)
    out = np.eye(4)
    if joint.type in ("revolute", "continuous"):
        out[:3, :3] = pin.exp3(axis / np.linalg.norm(axis) * q)
    elif joint.type == "prismatic":
        out[:3, 3] = axis / np.linalg.norm(axis) * q
    return out


def _body(parent, urdf, clm, link_name, placement, joint, children):
    body = etree.SubElement(parent, "body", name=link_name)
    body.set("pos", format_numbers(placement[:3, 3]))
    body.set("quat", _quat(placement[:3, :3]))
    if joint is not None:
        _joint(body, clm, joint)
    link = urdf.link_map[link_name]
    _inertial(body, link)
    for visual in link.visuals:
        _geom(body, visual)
    for child in children.get(link_name, []):
        motion = (
            _floating_motion(clm, child) if child.type == "floating" else _joint_motion(clm, child)
        )
        _body(body, urdf, clm, child.child, child.origin @ motion, child, children)


def _floating_motion(clm, joint):
    """The floating joint's motion at home (from the configuration of the URDF model)."""
    jid = clm.model.getJointId(joint.name)
    idx = clm.model.joints[jid].idx_q
    return pin.XYZQUATToSE3(clm.q_home[idx : idx + 7]).homogeneous


def _joint(body, clm, joint):
    if joint.type == "fixed":
        return
    if joint.type == "floating":
        etree.SubElement(body, "joint", name=joint.name, type="free")
        return
    if joint.type not in ("revolute", "continuous", "prismatic"):
        raise ModelError(
            f"{clm.path}: joint {joint.name!r} of type {joint.type} has no MJCF form here"
        )
    jid = clm.model.getJointId(joint.name)
    home = clm.q_home[clm.model.joints[jid].idx_q]
    kind = "slide" if joint.type == "prismatic" else "hinge"
    element = etree.SubElement(
        body,
        "joint",
        name=joint.name,
        type=kind,
        axis=format_numbers(joint.axis),
        ref=format_numbers(home),
    )
    if joint.limit is not None and joint.type != "continuous" and joint.limit.lower is not None:
        element.set("range", format_numbers((joint.limit.lower, joint.limit.upper)))


def _inertial(body, link):
    inertial = link.inertial
    if inertial is None:
        etree.SubElement(body, "inertial", pos="0 0 0", mass="1e-3", diaginertia="1e-6 1e-6 1e-6")
        return
    i = inertial.inertia
    etree.SubElement(
        body,
        "inertial",
        pos=format_numbers(inertial.origin[:3, 3]),
        mass=format_numbers(inertial.mass),
        fullinertia=format_numbers((i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2])),
    )


def _geom(body, visual):
    g = visual.geometry
    size: Any
    if g.cylinder is not None:
        kind, size = "cylinder", (g.cylinder.radius, g.cylinder.length / 2)
    elif g.sphere is not None:
        kind, size = "sphere", (g.sphere.radius,)
    elif g.box is not None:
        kind, size = "box", np.asarray(g.box.size) / 2
    else:
        return  # meshes stay with the URDF: the MJCF copy draws the primitive shapes
    origin = visual.origin if visual.origin is not None else np.eye(4)
    color = visual.material.color.rgba if visual.material and visual.material.color else None
    geom = etree.SubElement(
        body,
        "geom",
        type=kind,
        size=format_numbers(size),
        pos=format_numbers(origin[:3, 3]),
        quat=_quat(origin[:3, :3]),
        contype="0",
        conaffinity="0",
        mass="0",
    )
    if color is not None:
        geom.set("rgba", format_numbers(color))


def _equality(root, clm, spec):
    equality = etree.SubElement(root, "equality")
    for loop in spec.loops:
        if loop.kind != "spherical":
            raise ModelError(
                f"{clm.path}: loop {loop.name!r} is {loop.kind}; the MJCF export takes "
                "spherical loops (Pinocchio 4.1's MJCF reader makes no loop of a <weld>)"
            )
        first, second = loop.sides
        etree.SubElement(
            equality,
            "connect",
            name=loop.name,
            body1=first.frame,
            body2=second.frame,
            anchor=format_numbers(first.xyz),
        )


def _custom_data(root, clm, spec):
    custom = etree.SubElement(root, "custom")
    for name, value in (
        ("platform", spec.platform),
        ("motion", spec.motion),
        ("selection", spec.selection),
    ):
        if value:
            etree.SubElement(custom, "text", name=PM + name, data=value)
    for point in spec.points:
        if point.frame != spec.platform:
            raise ModelError(
                f"{clm.path}: point {point.name!r} is on {point.frame!r}; the MJCF export "
                "takes points on the platform"
            )
        etree.SubElement(
            custom, "numeric", name=f"{PM}point:{point.name}", data=format_numbers(point.xyz)
        )
    etree.SubElement(custom, "numeric", name=PM + "home", data=format_numbers(clm.home_pose))
