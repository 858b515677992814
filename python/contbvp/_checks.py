"""Argument checks shared by solve_bvp and continuation, with scipy's messages."""

import numpy as np


def check_mesh_and_guess(x, y):
    """Return ``x`` and ``y`` as float arrays, checked as scipy checks them."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 1:
        raise ValueError("`x` must be 1 dimensional.")
    if x.shape[0] < 2:
        raise ValueError(f"`x` must have at least 2 nodes, but has {x.shape[0]}.")
    if not np.all(np.isfinite(x)):
        raise ValueError("`x` must be finite.")
    if np.any(np.diff(x) <= 0):
        raise ValueError("`x` must be strictly increasing.")
    y = np.asarray(y)
    if np.iscomplexobj(y):
        raise TypeError("complex `y` is not supported: split it into real and imaginary parts.")
    try:
        y = y.astype(float)
    except (TypeError, ValueError) as e:
        raise TypeError(f"`y` must be real floating-point values: {e}") from None
    if y.ndim != 2:
        raise ValueError(f"`y` is expected to have 2 dimensions, but actually has {y.ndim}.")
    if y.shape[1] != x.shape[0]:
        raise ValueError(
            f"`y` is expected to have {x.shape[0]} columns, but actually has {y.shape[1]}."
        )
    if not np.all(np.isfinite(y)):
        raise ValueError("`y` must be finite.")
    return x, y


def check_params(p):
    """Return ``p`` as a float array (empty for None) and whether it was given."""
    if p is None:
        return np.zeros(0), False
    p = np.asarray(p)
    if np.iscomplexobj(p):
        raise TypeError("complex `p` is not supported.")
    p = p.astype(float)
    if p.ndim != 1:
        raise ValueError("`p` must be 1 dimensional.")
    return p, True


def check_return(name, value, shape):
    """``value`` as a float array of ``shape``, else scipy's error."""
    arr = np.asarray(value)
    if np.iscomplexobj(arr):
        raise TypeError(f"`{name}` returned complex values, which are not supported.")
    arr = arr.astype(float)
    if arr.shape != shape:
        raise ValueError(
            f"`{name}` return is expected to have shape {shape}, but actually has {arr.shape}."
        )
    return arr


def check_common(order, error_control, threads):
    if order not in (4, 6):
        raise ValueError(f"`order` must be 4 or 6, got {order!r}.")
    if error_control not in ("residual", "error"):
        raise ValueError(f'`error_control` must be "residual" or "error", got {error_control!r}.')
    if threads is not None and (not isinstance(threads, (int, np.integer)) or threads < 1):
        raise ValueError(f"`threads` must be None or a positive integer, got {threads!r}.")
