"""The old name of the file loader (:mod:`pm_dhj.formats.loader`)."""

from pm_dhj.formats.loader import load

__all__ = ["load"]
