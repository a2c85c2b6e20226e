"""Read-only numpy arrays: the array fields of frozen value types that cannot change.

A frozen dataclass holding a writeable array can still change in place (``value.xy[0] = 1``);
one whose arrays are read-only cannot, short of turning their flag back on (which nothing
does). ``frozen_array`` makes such a field; ``is_frozen_array`` tells one, which is how the
run log's recorder knows a value it met before is unchanged without looking inside it
(``pico_bt.review.runlog.values.Copier``).

An array is frozen when it is read-only and so is every array it is a view of, down to the
one that owns the memory: a read-only view of a writeable array (``PointWindow.columns``)
still changes when its base does. A base that is not an array (a buffer) is not trusted.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ["frozen_array", "is_frozen_array"]


def is_frozen_array(a: np.ndarray[Any, Any]) -> bool:
    """Whether ``a`` and every array it is a view of are read-only (its memory cannot be
    written through any of them)."""
    while True:
        if a.flags.writeable:
            return False
        base = a.base
        if base is None:
            return True
        if not isinstance(base, np.ndarray):
            return False
        a = base


def frozen_array(a: npt.ArrayLike) -> npt.NDArray[Any]:
    """``a`` when it is a frozen array already (``is_frozen_array``), else a read-only copy
    of it as an array (same values, dtype and shape)."""
    if isinstance(a, np.ndarray) and is_frozen_array(a):
        return a
    out = np.array(a)
    out.flags.writeable = False
    return out
