"""Views stage, colours: the log colour scale of ``cond(J_dh)`` and the status colours.

One scale paints everything the views draw: the platform plate and indicator disc of a pose,
the points of a serial arm, the cloud of a sweep's visited poses, and the legend's bar. A
singular pose is magenta, a pose outside the joint limits cyan (as in the sweep maps), an
unreachable one grey.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import matplotlib
import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.errors import InputError

RGB = Tuple[float, float, float]  # typing.Tuple: Sphinx documents it as an alias
"""A colour as ``(r, g, b)``, each in [0, 1]."""

COLORMAP = "viridis"
SINGULAR_RGB: RGB = (1.0, 0.0, 1.0)
UNREACHABLE_RGB: RGB = (0.6, 0.6, 0.6)
LIMIT_RGB: RGB = (0.09, 0.745, 0.812)  # #17becf, as in the sweep maps

COLOR_BY = ("cond", "lti")
"""What the platform's colour shows: ``cond`` = cond(J_dh); ``lti`` = the local transmission
index, drawn as 1/LTI on the same log scale (1: perfect transmission, large: near a
singularity)."""


@dataclass(frozen=True)
class ColorScale:
    """Log colour scale of ``cond(J_dh)`` between ``low`` and ``high``.

    >>> ColorScale(1.0, 100.0).position(10.0)
    0.5
    """

    low: float = 1.0
    high: float = 1000.0

    def position(self, cond: float) -> float:
        """Place of ``cond`` on the bar, in [0, 1] (log scale, clipped)."""
        t = (np.log10(cond) - np.log10(self.low)) / (np.log10(self.high) - np.log10(self.low))
        return float(np.clip(t, 0.0, 1.0))

    def rgb(self, cond: float, status: str = "ok") -> RGB:
        """RGB in [0, 1] for a condition number (magenta if singular, cyan outside the joint
        limits, grey if unreachable)."""
        if status == "singular" or (status == "ok" and not np.isfinite(cond)):
            return SINGULAR_RGB
        if status == "limit":
            return LIMIT_RGB
        if status != "ok":
            return UNREACHABLE_RGB
        r, g, b = matplotlib.colormaps[COLORMAP](self.position(cond))[:3]
        return float(r), float(g), float(b)

    def css_gradient(self, stops: int = 11) -> str:
        """The colour bar as a CSS ``linear-gradient`` of ``stops`` colours, low to high."""
        cmap = matplotlib.colormaps[COLORMAP]
        colors = [matplotlib.colors.to_hex(cmap(t)) for t in np.linspace(0, 1, stops)]
        return f"linear-gradient(to right, {', '.join(colors)})"


def rgb_int(rgb: tuple[float, ...]) -> int:
    """``(r, g, b)`` in [0, 1] -> 0xRRGGBB as meshcat materials take it."""
    r, g, b = (int(round(255 * c)) for c in rgb)
    return (r << 16) + (g << 8) + b


def parse_cond_range(cond_range: str) -> ColorScale:
    """``"LOW:HIGH"`` -> :class:`ColorScale` (log scale, 0 < LOW < HIGH)."""
    try:
        low, high = (float(v) for v in str(cond_range).split(":"))
    except ValueError:
        raise InputError(f"cond_range={cond_range!r}: not LOW:HIGH", param="cond_range") from None
    if not (0 < low < high and np.isfinite(high)):
        raise InputError(
            f"cond_range={cond_range!r}: need 0 < LOW < HIGH < inf", param="cond_range"
        )
    return ColorScale(low, high)


def coloured_value(
    cond: ArrayLike, lti: ArrayLike, color_by: str
) -> tuple[NDArray[np.float64], str]:
    """The value drawn on the colour scale and its title."""
    if color_by == "lti":
        with np.errstate(divide="ignore", invalid="ignore"):
            return 1.0 / np.asarray(lti, dtype=float), "1/LTI (transmission)"
    return np.asarray(cond, dtype=float), "cond(J_dh)"


def cloud_scale(conds: NDArray[np.float64]) -> ColorScale:
    """Decades around the finite condition numbers (1st to 99th percentile)."""
    finite = conds[np.isfinite(conds)]
    if not finite.size:
        return ColorScale()
    low = 10 ** np.floor(np.log10(finite.min()))
    return ColorScale(low, max(10 ** np.ceil(np.log10(np.percentile(finite, 99))), 10 * low))
