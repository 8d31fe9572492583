"""DHJ stage: ``J_a``, the extended selection ``S``, ``J_dh = S V_p J_a`` and its indices.

``forward_jacobian`` (``J_a`` from ``G^T``), ``grammar`` / ``selection`` / ``enumerate`` (the
spec, ``S`` at a batch of poses, every valid choice), ``indices`` and ``evaluate`` (a pose batch
through all of them, :func:`query` for one configuration).
"""

from pm_dhj.dhj.arm import conventional_conds, evaluate_arm, query_arm
from pm_dhj.dhj.enumerate import (
    candidate_rows,
    selection_candidates,
    selections_at,
    square_selections,
    term_row,
)
from pm_dhj.dhj.evaluate import (
    Evaluation,
    PoseJacobians,
    check_dependent_coordinates,
    check_poses,
    evaluate,
    evaluate_state,
    query,
    selection_of,
)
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
