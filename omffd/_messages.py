"""Values in error and warning messages, written as plain Python numbers.

Numpy 2 shows its scalars with their type (``repr(np.float64(5.0)) == "np.float64(5.0)"``), so
a value computed from an array, or a numpy scalar a caller passed, would reach a message as
``[np.float64(5.0), np.float64(0.0)]`` or ``got min np.float64(-1.0)``. :func:`plain` writes
it as a user typed it: ``[5.0, 0.0]``, ``-1.0``.
"""

import numpy as np

__all__ = ["as_python", "plain"]

#: Longest text of one value in a message; longer ones end in " ...".
MAX_CHARS = 80


def as_python(value):
    """Return ``value`` with numpy scalars and arrays replaced by Python numbers and lists.

    Parameters
    ----------
    value : object
        A number, an array, or a list or tuple of them (anything else is returned as is).

    Returns
    -------
    object
        Arrays and lists of more than :data:`MAX_CHARS` items are cut to that many (they are
        for messages, which cut them anyway).
    """
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value[:MAX_CHARS].tolist() if value.ndim else value.item()  # the rest is cut
    if isinstance(value, (list, tuple)):
        items = [as_python(v) for v in value[:MAX_CHARS]]
        return tuple(items) if isinstance(value, tuple) else items
    return value


def plain(value, limit=MAX_CHARS):
    """Return ``repr(value)`` with numbers, lists and arrays written as plain Python values.

    Parameters
    ----------
    value : object
        A number (Python or numpy), a string, an array, or a list or tuple of them.
    limit : int
        Longest text returned; a longer one is cut and ends in ``" ..."`` (and the
        closing bracket).

    Returns
    -------
    str

    Examples
    --------
    >>> import numpy as np
    >>> plain(np.float64(-1.0)), plain([np.float64(5.0), 0.0]), plain(np.arange(3))
    ('-1.0', '[5.0, 0.0]', '[0, 1, 2]')
    >>> plain("box"), plain(np.int64(3)), plain(np.True_)
    ("'box'", '3', 'True')
    """
    text = repr(as_python(value))
    if len(text) > limit:
        close = {"[": "]", "(": ")"}.get(text[0], "")
        text = text[: limit - 4 - len(close)] + " ..." + close
    return text
