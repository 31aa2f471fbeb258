"""The shallow copy a transform call makes of its input, in fewer interpreter steps than PyG's.

PyG's ``BaseTransform.__call__`` copies its input with ``copy.copy``: ``Data.__copy__`` copies
the object's ``__dict__``, then ``copy.copy`` of its store (``BaseStorage.__copy__``: the
store's ``__dict__`` but its cached attribute kinds, and a copy of its attribute dict), then
sets the store's parent through ``BaseStorage.__setattr__``. Through the ``copy`` module's
dispatch and PyG's ``__setattr__`` that is some 2.5 us, a third of PyG's own flip and some
5 % of a perturbation of 256 skeletons. :func:`shallow_copy` does the same steps on the two
``__dict__``s directly, for the classes whose copies are PyG's own (any other class is copied
by ``copy.copy``); ``tests/test_augment_calls.py`` checks that both copies hold the same.
"""

from __future__ import annotations

import copy
import weakref

from torch_geometric.data import Batch, Data
from torch_geometric.data.storage import BaseStorage

_DATA_COPY = Data.__copy__
_STORE_COPY = BaseStorage.__copy__


def shallow_copy(data: Data) -> Data:
    """``copy.copy(data)``, and for a ``Batch`` its own copy of the slice tables (as
    :func:`graphcloth.augment.base.own_slices` gives it): a new object and store sharing
    ``data``'s tensors, so that setting an attribute of the copy leaves ``data`` as it was.

    Parameters
    ----------
    data : Data or Batch
        Anything else is copied by ``copy.copy`` (and a ``Batch``'s tables then made its own).

    Returns
    -------
    Data or Batch
        The copy, of ``data``'s class.
    """
    cls = type(data)
    # Data.__copy__ not overridden: a Data (or Batch) whose __dict__ holds its store.
    store = data.__dict__.get("_store") if getattr(cls, "__copy__", None) is _DATA_COPY else None
    if (
        store is None
        or getattr(type(store), "__copy__", None) is not _STORE_COPY
        or type(store.__dict__.get("_mapping")) is not dict
    ):
        out = copy.copy(data)
    else:
        out = cls.__new__(cls)
        out.__dict__.update(data.__dict__)
        new_store = type(store).__new__(type(store))
        tables = new_store.__dict__
        tables.update(store.__dict__)
        tables.pop("_cached_attr", None)
        tables["_mapping"] = tables["_mapping"].copy()
        # As BaseStorage.__setattr__ keeps a parent: by a weak reference.
        tables["_parent"] = weakref.ref(out)
        out.__dict__["_store"] = new_store
    # A class test through the MRO: isinstance goes through PyG's ABCMeta (some 0.2 us).
    if Batch in type(out).__mro__:
        tables = out._store.__dict__
        tables["_slice_dict"] = dict(tables["_slice_dict"])
        tables["_inc_dict"] = dict(tables["_inc_dict"])
    return out
