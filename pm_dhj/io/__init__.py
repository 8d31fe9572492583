"""Output stage: CSV tables, JSON and atomic writes (below study; reports: pm_dhj.reports)."""

from pm_dhj.io.atomic import atomic_folder, atomic_write_text
from pm_dhj.io.jsonable import dumps, print_json, to_jsonable
from pm_dhj.io.tables import write_csv

__all__ = ["atomic_folder", "atomic_write_text", "dumps", "print_json", "to_jsonable", "write_csv"]
