"""The argument checks of the compiled entry (eomgen.compiled): one state, a batch of states,
and a value shared by every state or given per state, as C-contiguous float arrays, with
errors that name the argument as the NumPy module's do."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np


def fill(buffer: np.ndarray, value: Any, name: str, size: int) -> None:
    """Copy one argument vector of `size` reals into `buffer`, refusing any other shape."""
    if type(value) is not np.ndarray or value.dtype != np.float64:
        value = real(value, name)
    if value.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},), got {value.shape}")
    buffer[:] = value


def real(value: Any, name: str) -> np.ndarray:
    """`value` as an array of floats, refusing complex numbers and non-numbers by name."""
    try:
        array = np.asarray(value)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be an array of real numbers: {error}") from None
    if array.dtype.kind not in "fiu":
        raise (ValueError if array.dtype.kind == "c" else TypeError)(
            f"{name} must hold real numbers, got dtype {array.dtype}"
        )
    return np.asarray(array, dtype=float, order="C")


def rows_of(value: Any, name: str, size: int) -> np.ndarray:
    """A (k, size) C-contiguous float array."""
    array = real(value, name)
    if array.ndim != 2 or array.shape[1] != size:
        raise ValueError(f"{name} must have shape (k, {size}), got {array.shape}")
    return array


def per_row(value: Any, name: str, count: int, size: int | None) -> tuple[np.ndarray, int]:
    """One value for every row (step 0) or one per row (step = its size), as a float array
    of at least one element (a pointer to it is always valid)."""
    array = real(value, name)
    width = 1 if size is None else size
    one: Sequence[int] = () if size is None else (size,)
    if array.shape == tuple(one):
        flat = array.reshape(-1) if array.size else np.zeros(1)
        return flat, 0
    if array.shape == (count, *one):
        return (array if array.size else np.zeros(1)), width
    expected = f"() or ({count},)" if size is None else f"({size},) or ({count}, {size})"
    raise ValueError(f"{name} must have shape {expected}, got {array.shape}")
