"""DHJ stage, selection grammar: :mod:`pm_dhj.core.grammar`, under its former name.

The grammar is a top-level helper, so that the model stage can check a declared selection
when a model loads.
"""

from pm_dhj.core.grammar import DIRECTIONS, MAX_FACTOR, MIN_FACTOR, SelectionSpec, Term

__all__ = ["DIRECTIONS", "MAX_FACTOR", "MIN_FACTOR", "SelectionSpec", "Term"]
