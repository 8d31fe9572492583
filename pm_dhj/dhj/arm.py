"""DHJ stage, serial arms: the names of the first releases, re-exported from :mod:`pm_dhj.dhj.api`.

For an arm ``J_a`` is the geometric Jacobian ``J`` (6 x n) of the end-effector frame (no loops,
no ``G``): ``J_dh = S V_p J`` (seed eq. jdh with ``J_a = J``) is ``6 x n``. An arm goes through
the one door (``evaluate(arm, Actuators(q))``, ``query(arm, actuated=q)``);
:func:`evaluate_arm` and :func:`query_arm` are its deprecated aliases.
"""

from pm_dhj.dhj.api import CONVENTIONAL_UNITS, conventional_conds, evaluate_arm, query_arm

__all__ = ["CONVENTIONAL_UNITS", "conventional_conds", "evaluate_arm", "query_arm"]
