"""Core: the vocabulary every stage shares and that imports nothing of pm_dhj above it.

Errors and statuses, units and conventions (twist, wrench, Euler angles), rotations and
spatial helpers, input validation, the selection grammar, read-only arrays, progress bars and
child processes. ``pm_dhj.errors``, ``pm_dhj.statuses``, ``pm_dhj.units``,
``pm_dhj.conventions``, ``pm_dhj.rotations``, ``pm_dhj.spatial`` and ``pm_dhj.validate`` are
the same modules under their old names.
"""

__all__: list[str] = []
