"""Progress bars of long work (tqdm), imported only when a bar is made."""

from __future__ import annotations

from typing import TYPE_CHECKING, Iterable, Optional

if TYPE_CHECKING:  # annotations only
    from tqdm.std import tqdm


def progress_bar(iterable: Optional[Iterable[object]] = None, **options: object) -> tqdm:
    """A :class:`tqdm.tqdm` bar over ``iterable`` (or one updated by hand: ``total=``); the
    keywords are tqdm's (``desc``, ``total``, ``disable``, ``leave``, ...)."""
    from tqdm import tqdm  # 20 ms (with its CLI, logging): only where work is long

    return tqdm(iterable, **options)


__all__ = ["progress_bar"]
