"""Output stage: CSV tables, JSON and atomic writes (below study; reports: pm_dhj.reports)."""

from .atomic import atomic_folder, atomic_write_text
from .jsonable import dumps, print_json, to_jsonable
from .tables import write_csv

__all__ = ["atomic_folder", "atomic_write_text", "dumps", "print_json", "to_jsonable", "write_csv"]
