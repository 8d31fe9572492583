"""Reports stage: the figures and words of studies (PNG maps, Markdown reports, summaries).

Above ``study`` (it reads study results) and below ``cli``; the plain outputs it writes with
(CSV tables, JSON, atomic folders) are ``pm_dhj.io``, below ``study``.
"""

from pm_dhj.reports.sweep_report import summarize, write_outputs

__all__ = ["summarize", "write_outputs"]
