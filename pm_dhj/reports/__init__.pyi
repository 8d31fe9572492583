# The names of pm_dhj.reports, imported on first use (lazy_loader.attach_stub reads the imports
# below; type checkers and IDEs read this stub as the package's interface): the reports import
# Matplotlib, which `import pm_dhj.reports` itself does not. lazy_loader takes relative imports
# only: the stubs are the one place in pm_dhj that writes them.
from . import design_report as design_report
from . import figures as figures
from . import joint_sweep_report as joint_sweep_report
from . import optimize_report as optimize_report
from . import sweep_report as sweep_report
from .design_report import plot_designs
from .figures import subplots
from .joint_sweep_report import write_joint_outputs
from .optimize_report import write_pareto_outputs
from .sweep_report import plot_maps, summarize, write_outputs

__all__ = [
    "plot_designs",
    "plot_maps",
    "subplots",
    "summarize",
    "write_joint_outputs",
    "write_outputs",
    "write_pareto_outputs",
]
