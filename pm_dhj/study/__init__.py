"""Study stage: workspace sweeps, the selection study, formulations compared, design studies."""

from pm_dhj.study.designs import DesignStudy, design_grid, design_study
from pm_dhj.study.formulation_tables import formulations_table, summarize_formulations
from pm_dhj.study.formulations import FORMULATIONS, compare
from pm_dhj.study.grid import Grid, as_grid
from pm_dhj.study.selection_study import study
from pm_dhj.study.sweep import SweepResult, engine_recipe, sweep

__all__ = [
    "DesignStudy",
    "FORMULATIONS",
    "Grid",
    "SweepResult",
    "as_grid",
    "compare",
    "design_grid",
    "design_study",
    "engine_recipe",
    "formulations_table",
    "study",
    "summarize_formulations",
    "sweep",
]
