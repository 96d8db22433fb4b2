"""Argument checks whose errors name the argument, what was expected and what was given.

Plain ``np.asarray(x, dtype=float)`` on a caller's value fails with numpy's words ("could not
convert string to float: 'x'"), which name neither the argument nor what it should be; these
helpers say ``dP must be numbers of shape (n, dim) = (25, 2), got 'x'``.
"""

import numbers

import numpy as np

from omffd._messages import plain

__all__ = ["float_array", "integer", "positive_real"]


def float_array(value, name, shape=None, shape_text=None):
    """Return ``value`` as a float ndarray (not a copy when it already is one).

    Parameters
    ----------
    value : array_like
        The caller's value.
    name : str
        The argument's name, for the messages.
    shape : tuple of int, optional
        The shape it must have.
    shape_text : str, optional
        How the messages write the shape (e.g. ``"(n, dim) = (25, 2)"``); default ``shape``.

    Returns
    -------
    ndarray

    Raises
    ------
    TypeError
        If ``value`` is not numbers (a string, None, a ragged list, ...).
    ValueError
        If it has another shape.
    """
    want = shape_text or (str(tuple(shape)) if shape is not None else None)
    try:
        out = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        of = f" of shape {want}" if want else ""
        raise TypeError(f"{name} must be numbers{of}, got {plain(value)}") from None
    if shape is not None and out.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {want}, got {out.shape}")
    return out


def integer(value, name, lo=None, hi=None):
    """Return ``value`` as an int, checking its type and range ``lo <= value <= hi``.

    Parameters
    ----------
    value : int
        The caller's value (a Python or numpy integer; not a bool).
    name : str
        The argument's name, for the messages.
    lo, hi : int, optional
        Inclusive bounds.

    Returns
    -------
    int

    Raises
    ------
    TypeError
        If ``value`` is not an integer.
    ValueError
        If it is out of range.
    """
    if lo is not None and hi is not None:
        want = f"an integer in {lo}..{hi}"
    elif lo is not None:
        want = f"an integer >= {lo}"
    elif hi is not None:
        want = f"an integer <= {hi}"
    else:
        want = "an integer"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be {want}, got {plain(value)}")
    value = int(value)
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        raise ValueError(f"{name} must be {want}, got {value}")
    return value


def positive_real(value, name, what="a positive number"):
    """Return ``value`` as a float, which must be a finite number > 0.

    Parameters
    ----------
    value : float
        The caller's value (a Python or numpy real number; not a bool).
    name : str
        The argument's name, for the messages.
    what : str
        What it is, for the messages (``"a positive number"`` by default).

    Returns
    -------
    float

    Raises
    ------
    TypeError
        If ``value`` is not a real number.
    ValueError
        If it is not finite and positive.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be {what}, got {plain(value)}")
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be {what}, got {plain(value)}")
    return float(value)
