"""The one memo of railss: a bounded, least-recently-used table of prepared objects.

Everything railss derives from a vehicle is kept in one place with one size
rule (:data:`MEMO_SIZE` entries, the least recently used dropped first):

* the module-level :data:`MEMO` holds the prepared models
  (:class:`railss.model.prepared.PreparedModel`, keyed by vehicle and model)
  and the unit matrices of a geometry, which vehicles of one geometry share
  (:func:`railss.model.assembly.geometry_units`);
* each prepared object keeps what later stages derive from it on itself
  (:meth:`Derived.derived`: a weighting's spectral model, a closed loop, the
  shape rows of a grid), in its own :class:`LRU` of the same size, so that
  they go when the object goes, as pyMOR caches on its immutable models.

Pure functions of a few small constants (the beam's roots for a number of
modes, a weighting's poles for a standard's name) keep their own
``functools.lru_cache``: they hold no vehicle.
"""

from __future__ import annotations

import contextlib
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any, TypeVar

__all__ = ["LRU", "MEMO", "MEMO_SIZE", "Derived"]

T = TypeVar("T")

MEMO_SIZE = 64
"""Entries of every memo: prepared models and geometries in :data:`MEMO`, tables on an object."""


class LRU:
    """A bounded mapping of keys to values made on first use, the oldest dropped first.

    Parameters
    ----------
    size : int
        Most entries kept.
    """

    __slots__ = ("_data", "_lock", "size")

    def __init__(self, size: int = MEMO_SIZE) -> None:
        self.size = int(size)
        self._data: OrderedDict = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: Hashable, factory: Callable[[], T]) -> T:
        """The value of ``key``, made by ``factory()`` if it is not kept.

        A factory that raises keeps nothing, so the error comes again on the
        next call.

        Parameters
        ----------
        key : hashable
        factory : callable
            Makes the value, without arguments.

        Returns
        -------
        object
            The kept value.
        """
        data = self._data
        try:
            value = data[key]
        except KeyError:
            value = factory()
            with self._lock:
                data[key] = value
                while len(data) > self.size:
                    data.popitem(last=False)
            return value
        with contextlib.suppress(KeyError):  # dropped by another thread meanwhile
            data.move_to_end(key)
        return value

    def clear(self) -> None:
        """Forget every entry."""
        with self._lock:
            self._data.clear()

    def __len__(self) -> int:
        return len(self._data)


MEMO = LRU(MEMO_SIZE)
"""The prepared models and geometries of railss (the only module-level memo keyed by a vehicle)."""


class Derived:
    """Mixin: what later stages derive from an immutable object, kept on the object.

    A frozen dataclass with this mixin keeps its derived tables in its
    ``__dict__`` (not a field: equality and hash ignore it).  A later stage
    attaches its own table by a key of its choosing, so that an early stage's
    object never imports the stage that derives from it.
    """

    __slots__ = ()

    def derived(self, key: Hashable, factory: Callable[[], Any]) -> Any:
        """The table ``key`` of this object, made by ``factory()`` on first use.

        Parameters
        ----------
        key : hashable
            Names the table, e.g. ``("spectral", "en12299")``; a module uses
            keys that start with its own name.
        factory : callable
            Makes the table, without arguments.

        Returns
        -------
        object
        """
        memo = self.__dict__.get("_derived")
        if memo is None:
            memo = self.__dict__.setdefault("_derived", LRU(MEMO_SIZE))
        return memo.get(key, factory)
