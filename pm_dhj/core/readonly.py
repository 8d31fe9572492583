"""Read-only arrays: what engines and results expose can be read, never written.

An engine is an immutable description and a result a record of one evaluation; a NumPy array
they hand out is a *read-only view* (``flags.writeable = False``), so ``e.point_offsets[0] =
0.1`` and ``e.q_home *= 2`` raise ``ValueError`` before anything changes. A view, not the
array itself: the caller's own array (a pose batch passed in) stays writeable, and code that
wants to write takes a copy (``np.array(e.q_home)``).
"""

from __future__ import annotations

import dataclasses
from functools import cached_property
from typing import TYPE_CHECKING, Optional, TypeVar, cast, overload

import numpy as np

if TYPE_CHECKING:  # annotations only
    from _typeshed import DataclassInstance

Value = TypeVar("Value")


def readonly(value: Value) -> Value:
    """``value`` with every NumPy array in it a read-only view.

    Parameters
    ----------
    value : object
        An array, a tuple of values (frozen element-wise), or anything else (returned as is).

    Returns
    -------
    object
        A read-only view of a read-only copy of an array (the array itself if it is already
        such a view), a tuple of such values, or ``value`` unchanged.
    """
    if isinstance(value, np.ndarray):
        if _sealed(value):
            return cast(Value, value)
        # a view of a read-only copy: the caller's array stays theirs (writing it changes
        # nothing here), and the view cannot be made writeable again (its base is not)
        frozen = np.array(value, copy=True)
        frozen.flags.writeable = False
        view = frozen.view()
        view.flags.writeable = False
        return cast(Value, view)
    if type(value) is tuple:
        return cast(Value, tuple(readonly(v) for v in cast(tuple[object, ...], value)))
    return value


def _sealed(array: np.ndarray) -> bool:
    """``array`` is a read-only view of a read-only array that owns its data (what
    :func:`readonly` returns): ``setflags(write=True)`` on it raises."""
    base = array.base
    return (
        not array.flags.writeable
        and isinstance(base, np.ndarray)
        and not base.flags.writeable
        and base.base is None
    )


def freeze_fields(record: DataclassInstance) -> None:
    """Make every array field of the dataclass instance ``record`` a read-only view (call it
    from ``__post_init__``; works on frozen dataclasses).

    Parameters
    ----------
    record : dataclass instance
    """
    for f in dataclasses.fields(record):
        value = getattr(record, f.name)
        frozen = readonly(value)
        if frozen is not value:
            object.__setattr__(record, f.name, frozen)


class readonly_cached_property(cached_property[Value]):
    """:func:`functools.cached_property` whose cached value is :func:`readonly`."""

    @overload
    def __get__(
        self, instance: None, owner: Optional[type] = None
    ) -> readonly_cached_property[Value]: ...

    @overload
    def __get__(self, instance: object, owner: Optional[type] = None) -> Value: ...

    def __get__(self, instance: object, owner: Optional[type] = None) -> object:
        if instance is None:
            return self
        name = self.attrname
        if name is None:  # as functools.cached_property says it
            raise TypeError(
                "Cannot use cached_property instance without calling __set_name__ on it."
            )
        cache = instance.__dict__
        if name in cache:
            return cache[name]
        value = readonly(self.func(instance))
        cache[name] = value
        return value


__all__ = ["freeze_fields", "readonly", "readonly_cached_property"]
