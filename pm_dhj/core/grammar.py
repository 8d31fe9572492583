"""Selection grammar: the text spec of an extended selection matrix, parsed.

A top-level helper (not in :mod:`pm_dhj.dhj`): the model stage checks a declared selection when a
model loads, the DHJ stage compiles it into ``S``.

A spec has rows separated by ``;``; a row is a signed sum of terms; a term is ``DIR@P`` (the
``DIR`` in {x, y, z} component of the velocity of platform point ``P``, 1-based) or
``DIR@(P,Q,...)``: the ``DIR`` component of the velocity of a *virtual point* on the affine hull
of those points (:mod:`pm_dhj.dhj.selection` solves its weights). A term may carry a factor,
``0.5*z@1``. Errors name the row.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Union

from pm_dhj.core.errors import SelectionError

MIN_FACTOR, MAX_FACTOR = 1e-6, 1e6
"""Magnitudes a term's factor may take: a row is a combination of velocities, not a scaling
trick (``1e300*z@1`` would overflow the SVD)."""

DIRECTIONS = "xyz"
_NUMBER = r"(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_TERM = re.compile(
    rf"\s*(?P<sign>[+-])?\s*(?:(?P<coef>{_NUMBER})\s*\*)?\s*(?P<dir>[a-z]+)\s*@\s*"
    rf"(?P<pts>\d+|\(\s*\d+(?:\s*,\s*\d+)*\s*\))\s*"
)


@dataclass(frozen=True)
class Term:
    """``coefficient * DIR@(points)``; ``direction`` 0..2, ``points`` 0-based."""

    direction: int
    points: tuple
    coefficient: float = 1.0

    def label(self) -> str:
        pts = [str(p + 1) for p in self.points]
        where = pts[0] if len(pts) == 1 else "(" + ",".join(pts) + ")"
        return f"{DIRECTIONS[self.direction]}@{where}"


@dataclass(frozen=True)
class SelectionSpec:
    """A parsed selection spec: a tuple of rows, each a tuple of :class:`Term`."""

    rows: tuple

    @classmethod
    def parse(cls, text: Union[str, int], n_points: int) -> SelectionSpec:
        """Parse ``text`` for a model with ``n_points`` platform points.

        >>> str(SelectionSpec.parse("y@(1,3); z@1; z@2; z@3", 4))
        'y@(1,3); z@1; z@2; z@3'
        """
        if not isinstance(text, str):
            raise SelectionError(
                f"selection: {text!r} is not a text spec such as 'y@(1,3); z@1; z@2; z@3'"
            )
        rows = text.split(";")
        if not any(r.strip() for r in rows):
            raise SelectionError(
                "selection: empty spec; give rows such as 'y@(1,3); z@1; z@2; z@3'"
            )
        return cls(tuple(_parse_row(r, i + 1, n_points) for i, r in enumerate(rows)))

    def __str__(self):
        return "; ".join(_row_text(row) for row in self.rows)


def _row_text(row):
    out = ""
    for k, term in enumerate(row):
        sign = "-" if term.coefficient < 0 else "+"
        mag = abs(term.coefficient)
        body = term.label() if mag == 1.0 else f"{mag:g}*{term.label()}"
        out += (body if sign == "+" else "-" + body) if k == 0 else f" {sign} {body}"
    return out.replace(" + ", "+").replace(" - ", "-")


def _parse_row(text, row, n_points):
    if not text.strip():
        raise SelectionError(f"row {row}: empty (two ';' in a row?)", row=row)
    terms: list = []
    pos = 0
    while pos < len(text):
        match = _TERM.match(text, pos)
        if not match or (terms and not match.group("sign")):
            raise SelectionError(
                f"row {row}: cannot read {text[pos:].strip()!r}: expected DIR@P or DIR@(P,Q,...) "
                "joined by + or -",
                row=row,
            )
        terms.append(_make_term(match, row, n_points))
        pos = match.end()
    return tuple(terms)


def _make_term(match, row, n_points):
    direction = match.group("dir")
    if direction not in DIRECTIONS:
        raise SelectionError(f"row {row}: component {direction!r} is not one of x, y, z", row=row)
    points = tuple(int(p) for p in re.findall(r"\d+", match.group("pts")))
    for p in points:
        if not 1 <= p <= n_points:
            raise SelectionError(
                f"row {row}: point {p} does not exist (the model has {n_points} "
                f"points, numbered 1..{n_points})",
                row=row,
            )
    if len(set(points)) != len(points):
        raise SelectionError(f"row {row}: a point is repeated in {match.group('pts')}", row=row)
    coef = float(match.group("coef") or 1.0) * (-1.0 if match.group("sign") == "-" else 1.0)
    if not MIN_FACTOR <= abs(coef) <= MAX_FACTOR:
        raise SelectionError(
            f"row {row}: factor {match.group('coef')} is outside "
            f"{MIN_FACTOR:g}..{MAX_FACTOR:g} in magnitude",
            row=row,
        )
    return Term("xyz".index(direction), tuple(p - 1 for p in points), coef)
