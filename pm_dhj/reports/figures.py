"""Reports, figures without pyplot: no global figure list, no backend switch for the caller.

A :class:`matplotlib.figure.Figure` made directly renders with Agg on ``savefig`` and is freed
with its last reference, so writing a report leaves a notebook's backend and figures as they
were.
"""

from __future__ import annotations

from typing import Any, Literal, Optional, Union

from matplotlib.figure import Figure


def subplots(
    nrows: int = 1,
    ncols: int = 1,
    *,
    figsize: tuple[float, float],
    dpi: float = 100,
    layout: Optional[Literal["constrained", "compressed", "tight"]] = "constrained",
    squeeze: bool = True,
    sharex: Union[bool, Literal["none", "all", "row", "col"]] = False,
    sharey: Union[bool, Literal["none", "all", "row", "col"]] = False,
) -> tuple[Figure, Any]:  # the axes: one Axes or an array of them (matplotlib's Any)
    """``(figure, axes)`` as :func:`matplotlib.pyplot.subplots` returns them, pyplot-free.

    Parameters
    ----------
    nrows, ncols : int
    figsize : (float, float)
        Inches.
    dpi : float
    layout : str
        Matplotlib's layout engine.
    squeeze, sharex, sharey
        As :meth:`matplotlib.figure.Figure.subplots` takes them.
    """
    figure = Figure(figsize=figsize, dpi=dpi, layout=layout)
    return figure, figure.subplots(nrows, ncols, squeeze=squeeze, sharex=sharex, sharey=sharey)


__all__ = ["subplots"]
