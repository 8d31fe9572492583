"""Motion types such as ``TyTzRxRy``: which twist components are independent.

Twist components are ordered ``v_x, v_y, v_z, w_x, w_y, w_z`` (indices 0..5). A motion type
lists the independent ones (``T`` = translation = ``v``, ``R`` = rotation = ``w``); the
others are the *dependent* (parasitic) components that an extended selection must cancel.
"""
import re
from dataclasses import dataclass

from .errors import InputError

TWIST_NAMES = ("v_x", "v_y", "v_z", "w_x", "w_y", "w_z")
POSE_NAMES = ("x", "y", "z", "rx", "ry", "rz")
_TOKEN = re.compile(r"([TR])([xyz])")


@dataclass(frozen=True)
class MotionType:
    """Independent and dependent twist components of a mechanism.

    >>> m = MotionType.parse("TyTzRxRy")
    >>> m.independent, m.dependent
    ((1, 2, 3, 4), (0, 5))
    """

    name: str
    independent: tuple

    @classmethod
    def parse(cls, text):
        text = str(text).strip()
        tokens = _TOKEN.findall(text)
        if not tokens or "".join(a + b for a, b in tokens) != text:
            raise InputError(f"motion type {text!r}: write it as e.g. TyTzRxRy (T/R followed by x/y/z)")
        indices = [(0 if kind == "T" else 3) + "xyz".index(axis) for kind, axis in tokens]
        if len(set(indices)) != len(indices):
            raise InputError(f"motion type {text!r}: a component is listed twice")
        return cls(text, tuple(sorted(indices)))

    @property
    def dof(self):
        return len(self.independent)

    @property
    def dependent(self):
        return tuple(i for i in range(6) if i not in self.independent)

    @property
    def dependent_coords(self):
        """Pose coordinates (of x, y, z, rx, ry, rz) that the loops fix."""
        return tuple(POSE_NAMES[i] for i in self.dependent)
