"""Reports stage: the figures and words of studies (PNG maps, Markdown reports, summaries).

Above ``study`` (it reads study results) and below ``viz`` and ``cli``; the plain outputs it
writes with (CSV tables, JSON, atomic folders) are ``pm_dhj.io``, below ``study``.

One module per study: :mod:`~pm_dhj.reports.sweep_report` (a pose sweep: ``summarize``,
``write_outputs``, ``plot_maps``), :mod:`~pm_dhj.reports.joint_sweep_report`
(``write_joint_outputs``), :mod:`~pm_dhj.reports.design_report` (a design study's
``write_outputs``, ``plot_designs``), :mod:`~pm_dhj.reports.optimize_report` (an optimization's
``write_outputs``, ``write_pareto_outputs``), and :mod:`~pm_dhj.reports.figures`
(``subplots``: figures without pyplot). The names and the modules are imported on first use
(``lazy_loader``; the list is ``__init__.pyi``): ``import pm_dhj.reports`` loads no Matplotlib.
"""

import lazy_loader

__getattr__, _lazy_dir, _lazy_names = lazy_loader.attach_stub(__name__, __file__)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_lazy_dir()))

__all__ = [
    "plot_designs",
    "plot_maps",
    "subplots",
    "summarize",
    "write_joint_outputs",
    "write_outputs",
    "write_pareto_outputs",
]
