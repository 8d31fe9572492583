"""Sensitivity stage, dual numbers: exact forward-mode derivatives of closed-form code.

A :class:`Dual` ``a + b ε`` (``ε² = 0``) carries a value and its derivative with respect to
one parameter through arithmetic, powers and the elementary functions. NumPy's ufuncs on
object arrays call the element's method of the same name (``np.sqrt(x)`` -> ``x.sqrt()``),
so closed-form code written with NumPy (the generator's placements, the closed forms' home
inverse kinematics) and xacro's ``math`` expressions evaluate on duals unchanged. Nothing is
approximated: the derivative part is the chain rule, to rounding.
"""

from __future__ import annotations

import math
from typing import Union

import numpy as np
from numpy.typing import NDArray

Real = Union[float, int, "Dual"]


class Dual:
    """A dual number ``value + tangent ε``: the value of an expression and its derivative."""

    __slots__ = ("value", "tangent")

    def __init__(self, value: float, tangent: float = 0.0) -> None:
        self.value = float(value)
        self.tangent = float(tangent)

    # --- conversion ---------------------------------------------------------------------
    def __float__(self) -> float:
        """The value, where the derivative is 0 (nothing is lost); else a TypeError: a
        conversion that would drop a derivative is refused, never silent."""
        if self.tangent != 0.0:
            raise TypeError("a Dual number was converted to float: that would drop its derivative")
        return self.value

    def __repr__(self) -> str:
        return f"Dual({self.value!r}, {self.tangent!r})"

    def __hash__(self) -> int:
        return hash((self.value, self.tangent))

    # --- arithmetic ---------------------------------------------------------------------
    def __add__(self, other: Real) -> Dual:
        o = lift(other)
        if o is NotImplemented:
            return NotImplemented
        return Dual(self.value + o.value, self.tangent + o.tangent)

    __radd__ = __add__

    def __sub__(self, other: Real) -> Dual:
        o = lift(other)
        if o is NotImplemented:
            return NotImplemented
        return Dual(self.value - o.value, self.tangent - o.tangent)

    def __rsub__(self, other: Real) -> Dual:
        o = lift(other)
        if o is NotImplemented:
            return NotImplemented
        return o - self

    def __mul__(self, other: Real) -> Dual:
        o = lift(other)
        if o is NotImplemented:
            return NotImplemented
        return Dual(self.value * o.value, self.tangent * o.value + self.value * o.tangent)

    __rmul__ = __mul__

    def __truediv__(self, other: Real) -> Dual:
        o = lift(other)
        if o is NotImplemented:
            return NotImplemented
        v = self.value / o.value
        return Dual(v, (self.tangent - v * o.tangent) / o.value)

    def __rtruediv__(self, other: Real) -> Dual:
        o = lift(other)
        if o is NotImplemented:
            return NotImplemented
        return o / self

    def __pow__(self, other: Real) -> Dual:
        o = lift(other)
        if o is NotImplemented:
            return NotImplemented
        if o.tangent == 0.0:
            n = o.value
            v = self.value**n
            d = 0.0 if self.tangent == 0.0 else n * self.value ** (n - 1) * self.tangent
            return Dual(v, d)
        return (o * self.log()).exp()

    def __rpow__(self, other: Real) -> Dual:
        o = lift(other)
        if o is NotImplemented:
            return NotImplemented
        return o**self

    def __mod__(self, other: Real) -> Dual:
        o = lift(other)
        if o is NotImplemented:
            return NotImplemented
        k = math.floor(self.value / o.value)
        return Dual(self.value - k * o.value, self.tangent - k * o.tangent)

    def __rmod__(self, other: Real) -> Dual:
        o = lift(other)
        if o is NotImplemented:
            return NotImplemented
        return o % self

    def __neg__(self) -> Dual:
        return Dual(-self.value, -self.tangent)

    def __pos__(self) -> Dual:
        return self

    def __abs__(self) -> Dual:
        return self if self.value >= 0 else -self

    # --- comparisons: by value (branches of closed forms) --------------------------------
    def __lt__(self, other: Real) -> bool:
        return self.value < _value(other)

    def __le__(self, other: Real) -> bool:
        return self.value <= _value(other)

    def __gt__(self, other: Real) -> bool:
        return self.value > _value(other)

    def __ge__(self, other: Real) -> bool:
        return self.value >= _value(other)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, (Dual, int, float, np.floating, np.integer)):
            return self.value == _value(other)
        return NotImplemented

    def __ne__(self, other: object) -> bool:
        result = self.__eq__(other)
        return result if result is NotImplemented else not result

    def __bool__(self) -> bool:
        return self.value != 0.0

    # --- elementary functions (NumPy's ufuncs call these on object arrays) ---------------
    def sqrt(self) -> Dual:
        v = math.sqrt(self.value)
        return Dual(v, self.tangent / (2.0 * v) if self.tangent else 0.0)

    def exp(self) -> Dual:
        v = math.exp(self.value)
        return Dual(v, v * self.tangent)

    def log(self) -> Dual:
        return Dual(math.log(self.value), self.tangent / self.value)

    def log10(self) -> Dual:
        return Dual(math.log10(self.value), self.tangent / (self.value * math.log(10.0)))

    def sin(self) -> Dual:
        return Dual(math.sin(self.value), math.cos(self.value) * self.tangent)

    def cos(self) -> Dual:
        return Dual(math.cos(self.value), -math.sin(self.value) * self.tangent)

    def tan(self) -> Dual:
        c = math.cos(self.value)
        return Dual(math.tan(self.value), self.tangent / (c * c))

    def arcsin(self) -> Dual:
        return Dual(math.asin(self.value), self.tangent / math.sqrt(1.0 - self.value**2))

    def arccos(self) -> Dual:
        return Dual(math.acos(self.value), -self.tangent / math.sqrt(1.0 - self.value**2))

    def arctan(self) -> Dual:
        return Dual(math.atan(self.value), self.tangent / (1.0 + self.value**2))

    def arctan2(self, other: Real) -> Dual:
        """``atan2(self, other)`` (NumPy's ``np.arctan2(y, x)`` calls ``y.arctan2(x)``)."""
        x = lift(other)
        y = self
        r2 = y.value**2 + x.value**2
        return Dual(
            math.atan2(y.value, x.value), (x.value * y.tangent - y.value * x.tangent) / r2
        )

    def hypot(self, other: Real) -> Dual:
        o = lift(other)
        return (self * self + o * o).sqrt()

    def sinh(self) -> Dual:
        return Dual(math.sinh(self.value), math.cosh(self.value) * self.tangent)

    def cosh(self) -> Dual:
        return Dual(math.cosh(self.value), math.sinh(self.value) * self.tangent)

    def tanh(self) -> Dual:
        t = math.tanh(self.value)
        return Dual(t, (1.0 - t * t) * self.tangent)

    def radians(self) -> Dual:
        return self * (math.pi / 180.0)

    def degrees(self) -> Dual:
        return self * (180.0 / math.pi)

    def conjugate(self) -> Dual:
        return self

    def isfinite(self) -> bool:
        return math.isfinite(self.value) and math.isfinite(self.tangent)


def lift(x: object) -> Dual:
    """``x`` as a Dual (a plain number has derivative 0); NotImplemented for anything else."""
    if isinstance(x, Dual):
        return x
    if isinstance(x, (int, float, np.floating, np.integer)) and not isinstance(x, bool):
        return Dual(float(x), 0.0)
    if isinstance(x, bool):
        return Dual(float(x), 0.0)
    return NotImplemented


def _value(x: object) -> float:
    return x.value if isinstance(x, Dual) else float(x)  # type: ignore[arg-type]


def values(x: object) -> NDArray[np.float64]:
    """The value part of a number, Dual or (nested) array of them, as floats."""
    arr = np.asarray(x, dtype=object)
    return np.vectorize(_value, otypes=[float])(arr) if arr.size else arr.astype(float)


def tangents(x: object) -> NDArray[np.float64]:
    """The derivative part of a number, Dual or (nested) array of them (0 for plain numbers)."""
    arr = np.asarray(x, dtype=object)

    def one(e: object) -> float:
        return e.tangent if isinstance(e, Dual) else 0.0

    return np.vectorize(one, otypes=[float])(arr) if arr.size else arr.astype(float)


def is_dual(x: object) -> bool:
    """True where ``x`` is a Dual or an object array holding one."""
    if isinstance(x, Dual):
        return True
    arr = np.asarray(x, dtype=object) if isinstance(x, (list, tuple, np.ndarray)) else None
    return arr is not None and arr.dtype == object and any(isinstance(e, Dual) for e in arr.flat)


__all__ = ["Dual", "is_dual", "lift", "tangents", "values"]
