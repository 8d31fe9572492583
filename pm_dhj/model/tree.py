"""Model stage, the URDF tree: yourdfpy's reading and validation of a file's standard part.

Before Pinocchio builds a model, the standard URDF part is parsed and validated by yourdfpy
(``URDF.validate``: required names, joint types, limits), then its links and joints are checked
as a tree: every joint names a parent and a child that are links, no link is the child of two
joints, and there is exactly one root. Each problem is a one-line :class:`ModelError` naming the
file and the joint or links, instead of urdfdom's message on stderr.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ModelError

if TYPE_CHECKING:  # annotations only
    from pathlib import Path

    from yourdfpy.urdf import Robot


def _required_links(path, tree):
    """yourdfpy's parser fails with an AttributeError on a joint without ``<parent>`` or
    ``<child>``: name that joint first."""
    for joint in tree.getroot().findall("joint"):
        for tag in ("parent", "child"):
            element = joint.find(tag)
            if element is None or not element.get("link"):
                raise ModelError(
                    f"{path}:{joint.sourceline}: joint {joint.get('name')!r} has no <{tag} "
                    "link=...>"
                )


def read_standard_part(path: Path, tree: Any) -> tuple[Any, ...]:
    """The yourdfpy :class:`~yourdfpy.URDF` of the file, validated, and the warnings of its
    validation; a ModelError for a broken file.

    yourdfpy's incomplete-element findings (e.g. a ``<limit>`` without ``upper``, which
    urdfdom reads as 0 and real files such as Gepetto's contain) are warnings; malformed,
    broken-reference and unsupported ones are errors.
    """
    import yourdfpy  # heavy (trimesh, networkx): only where a file is validated

    _required_links(path, tree)
    try:
        # non-finite numbers make trimesh warn while parsing; they are refused by name later
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)
            urdf = yourdfpy.URDF.load(
                str(path), build_scene_graph=False, load_meshes=False, load_collision_meshes=False
            )
    except Exception as exc:  # yourdfpy's parser raises IndexError, ValueError, ... on bad text
        detail = str(exc) or type(exc).__name__
        raise ModelError(f"{path}: yourdfpy cannot read the URDF: {detail}") from None
    found: list = []

    def collect(errors):
        found.extend(errors)
        return not errors

    urdf.validate(validation_fn=collect)
    errors = [e for e in found if not isinstance(e, yourdfpy.URDFIncompleteError)]
    if errors:
        raise ModelError(f"{path}: invalid URDF (yourdfpy): {errors[0]}")
    check_tree(path, urdf.robot)
    return urdf, [f"yourdfpy: {e}" for e in found if e not in errors]


def check_tree(path: Path, robot: Robot) -> None:
    """Links and joints of a yourdfpy ``Robot`` form one tree; else a ModelError naming them."""
    links = {link.name for link in robot.links}
    parents: dict[str, str] = {}
    for joint in robot.joints:
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in links:
                raise ModelError(
                    f"{path}: joint {joint.name!r} names {role} link {link!r}, which is not "
                    "defined (a dangling joint)"
                )
        if joint.child in parents:
            raise ModelError(
                f"{path}: link {joint.child!r} is the child of two joints "
                f"({parents[joint.child]!r} and {joint.name!r}); close loops with pm:loop"
            )
        parents[joint.child] = joint.name
    roots = sorted(links - set(parents))
    if len(roots) != 1:
        raise ModelError(
            f"{path}: the links form {len(roots)} trees, not one (roots: "
            f"{', '.join(roots) or 'none: a cycle'}); join them with joints"
        )


__all__ = ["check_tree", "read_standard_part"]
