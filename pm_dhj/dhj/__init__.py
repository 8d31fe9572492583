"""DHJ stage: ``J_a``, the extended selection ``S``, ``J_dh = S V_p J_a`` and its indices.

``forward_jacobian`` (``J_a`` from ``G^T``), ``grammar`` / ``selection`` / ``enumerate`` (the
spec, ``S`` at a batch of poses, every valid choice), ``indices``, and the evaluation in three
parts: ``results`` (the records), ``pipeline`` (validation once, then every stage) and ``api``
(the one front door: :func:`evaluate` for a batch, :func:`query` for one configuration, of
every engine; ``evaluate`` the old module name, re-exporting them).
"""

from pm_dhj.dhj.api import conventional_conds, evaluate_arm, evaluate_checked, query_arm
from pm_dhj.dhj.enumerate import (
    candidate_rows,
    selection_candidates,
    selections_at,
    square_selections,
    term_row,
)

# through the old module (loaded first, so that the name ``evaluate`` of this package is the
# function, not the submodule pm_dhj.dhj.evaluate)
from pm_dhj.dhj.evaluate import evaluate, query
from pm_dhj.dhj.forward_jacobian import forward_jacobian, is_singular, singular_values
from pm_dhj.dhj.grammar import SelectionSpec, Term
from pm_dhj.dhj.indices import (
    condition_number,
    dimensionally_homogeneous_jacobian,
    frobenius_condition_number,
    global_conditioning_index,
    local_conditioning_index,
    manipulability,
)
from pm_dhj.dhj.pipeline import (
    check_dependent_coordinates,
    check_poses,
    evaluate_joint_state,
    evaluate_state,
    selection_of,
)
from pm_dhj.dhj.results import Evaluation, PoseJacobians
from pm_dhj.dhj.selection import CompiledSelection, compile_selection

__all__ = [
    "conventional_conds",
    "evaluate_arm",
    "query_arm",
    "CompiledSelection",
    "Evaluation",
    "PoseJacobians",
    "SelectionSpec",
    "Term",
    "candidate_rows",
    "check_dependent_coordinates",
    "check_poses",
    "compile_selection",
    "condition_number",
    "dimensionally_homogeneous_jacobian",
    "evaluate",
    "evaluate_checked",
    "evaluate_joint_state",
    "evaluate_state",
    "forward_jacobian",
    "frobenius_condition_number",
    "global_conditioning_index",
    "is_singular",
    "local_conditioning_index",
    "manipulability",
    "query",
    "selection_candidates",
    "selection_of",
    "selections_at",
    "singular_values",
    "square_selections",
    "term_row",
]
