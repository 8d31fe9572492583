"""Typed errors of pm_dhj.

Every error a user can provoke derives from :class:`PmDhjError`, so a caller (or the CLI)
catches one class and prints a one-line message that names the offending thing.
"""


class PmDhjError(Exception):
    """Base class of every error pm_dhj raises on bad input or an impossible request."""


class InputError(PmDhjError, ValueError):
    """A malformed value given by the user (pose string, unit, range, option)."""


class UnreachablePoseError(PmDhjError):
    """The pose cannot be reached; ``limb`` names the limb (1-based) that cannot close."""

    def __init__(self, message, limb=None, pose=None):
        super().__init__(message)
        self.limb = limb
        self.pose = pose


class SelectionError(PmDhjError, ValueError):
    """An extended selection matrix that is malformed, leaves dependent motion in, or is singular.

    ``row`` is the 1-based row of the selection spec at fault (``None`` if the rows are
    jointly dependent; then ``rows`` lists them).
    """

    def __init__(self, message, row=None, rows=None):
        super().__init__(message)
        self.row = row
        self.rows = rows


class ModelError(PmDhjError):
    """A model file (URDF, loop declaration, YAML) that cannot be used; names file and element."""


class ClosureError(PmDhjError):
    """Loop closure did not converge; carries the final residual (in model units) and the loop."""

    def __init__(self, message, residual=None, loop=None):
        super().__init__(message)
        self.residual = residual
        self.loop = loop
