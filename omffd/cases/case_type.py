"""Value types of case-file keys: what a key accepts, and how ``--help`` and errors say it.

A :class:`CaseType` checks one TOML value and returns it normalized (floats for numbers,
tuples for lists), or raises a ``ValueError`` ``expected <description>, got <value>`` that
the schema prefixes with the file, table and key. Lists whose length is that of the
deformation space (``"dim"``: 2 or 3) are checked once the space is known; before, any of
2 or 3 is accepted. The factories below build the types the case schemas use.

Examples
--------
>>> shape = vector(integer(lo=2))
>>> shape.describe(), shape.describe(dim=2)
('2 or 3 integers >= 2', '2 integers >= 2')
>>> shape.check([8, 6], dim=2)
(8, 6)
>>> shape.check("8x6", dim=2)
Traceback (most recent call last):
...
ValueError: expected 2 integers >= 2, got "8x6"
"""

import datetime
import json
import math

from omffd._messages import as_python

__all__ = ["CaseType", "boolean", "choice", "faces", "filename", "index_list", "integer",
           "number", "one_of", "points", "render", "symmetry_planes", "vector"]

_AXES = ("x", "y", "z")
_MAX_RENDER = 60


def render(value):
    """Return ``value`` as it would be written in TOML (shortened when long; numpy plain).

    Parameters
    ----------
    value : object
        A TOML value (bool, str, number, list, table, date) or a numpy number or array.

    Returns
    -------
    str
    """
    value = as_python(value)
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, str):
        text = json.dumps(value)
    elif isinstance(value, float):
        text = {math.inf: "inf", -math.inf: "-inf"}.get(value, "nan" if value != value
                                                         else repr(value))
    elif isinstance(value, (list, tuple)):
        text = "[" + ", ".join(render(v) for v in value) + "]"
    elif isinstance(value, dict):
        text = "{" + ", ".join(f"{k} = {render(v)}" for k, v in value.items()) + "}"
    elif isinstance(value, (datetime.date, datetime.time)):
        text = value.isoformat()
    else:
        text = repr(value)
    if len(text) > _MAX_RENDER:
        text = text[: _MAX_RENDER - 5] + " ..." + {"[": "]", "{": "}"}.get(text[0], "")
    return text


class CaseType:
    """The type of a case-file key.

    Parameters
    ----------
    noun, plural : str
        How one value and several values read (``"an integer"``, ``"integers"``).
    convert : callable
        ``convert(value, dim)`` returns the normalized value or raises ``ValueError`` with
        the detail (or ``""``) when ``value`` does not fit.
    qualifier : str
        Range or choices appended to the noun (``">= 2"``).
    dim_describe : callable, optional
        ``dim_describe(dim)`` replaces the noun when the description depends on the
        dimension (lists of ``dim`` entries).
    """

    def __init__(self, noun, plural, convert, qualifier="", dim_describe=None):
        self.noun, self.plural, self.qualifier = noun, plural, qualifier
        self._convert, self._dim_describe = convert, dim_describe

    def describe(self, dim=None):
        """Return what the key accepts, e.g. ``"2 numbers"``.

        Parameters
        ----------
        dim : {2, 3}, optional
            Dimension of the deformation space; ``None`` describes any dimension.

        Returns
        -------
        str
        """
        if self._dim_describe is not None:
            return self._dim_describe(dim)
        return f"{self.noun} {self.qualifier}".strip()

    def describe_plural(self, count):
        """Return ``"<count> <plural> <qualifier>"``, e.g. ``"2 integers >= 2"``.

        Parameters
        ----------
        count : int or str
            How many (``2``, or ``"2 or 3"``).

        Returns
        -------
        str
        """
        return f"{count} {self.plural} {self.qualifier}".strip()

    def check(self, value, dim=None):
        """Return ``value`` checked and normalized.

        Parameters
        ----------
        value : object
            The TOML value.
        dim : {2, 3}, optional
            Dimension of the deformation space, if known.

        Returns
        -------
        object
            The normalized value (a float for a number, a tuple for a list, ...).

        Raises
        ------
        ValueError
            ``expected <description>, got <value>`` (and a detail after a semicolon).
        """
        try:
            return self._convert(value, dim)
        except ValueError as err:
            detail = f"; {err}" if str(err) else ""
            raise ValueError(f"expected {self.describe(dim)}, got {render(value)}{detail}") \
                from None


def _is_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _range_text(lo, hi, lo_open, hi_open):
    if lo is not None and hi is not None:
        return f"in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
    if lo is not None:
        return f"{'>' if lo_open else '>='} {lo:g}"
    if hi is not None:
        return f"{'<' if hi_open else '<='} {hi:g}"
    return ""


def _in_range(x, lo, hi, lo_open, hi_open):
    return not ((lo is not None and (x < lo or (lo_open and x == lo)))
                or (hi is not None and (x > hi or (hi_open and x == hi))))


def number(lo=None, hi=None, lo_open=False, hi_open=False):
    """Return the type of a finite number (integer or float, read as a float) in a range.

    Parameters
    ----------
    lo, hi : float, optional
        Bounds of the range (none by default).
    lo_open, hi_open : bool
        Whether the bound itself is excluded.

    Returns
    -------
    CaseType
    """
    def convert(value, dim):
        if not _is_number(value):
            raise ValueError("")
        if not math.isfinite(value):
            raise ValueError("not finite")
        if not _in_range(value, lo, hi, lo_open, hi_open):
            raise ValueError("")
        return float(value)

    return CaseType("a number", "numbers", convert, _range_text(lo, hi, lo_open, hi_open))


def integer(lo=None, hi=None):
    """Return the type of an integer (not a float, not a boolean), optionally in a range.

    Parameters
    ----------
    lo, hi : int, optional
        Inclusive bounds (none by default).

    Returns
    -------
    CaseType
    """
    def convert(value, dim):
        if not isinstance(value, int) or isinstance(value, bool):
            raise ValueError("")
        if not _in_range(value, lo, hi, False, False):
            raise ValueError("")
        return int(value)

    return CaseType("an integer", "integers", convert, _range_text(lo, hi, False, False))


def boolean():
    """Return the type of ``true`` or ``false``.

    Returns
    -------
    CaseType
    """
    def convert(value, dim):
        if not isinstance(value, bool):
            raise ValueError("")
        return value

    return CaseType("true or false", "booleans (true or false)", convert)


def choice(*values):
    """Return the type of one of the given strings.

    Parameters
    ----------
    *values : str
        The accepted strings.

    Returns
    -------
    CaseType
    """
    def convert(value, dim):
        if value not in values or not isinstance(value, str):
            raise ValueError("")
        return value

    listing = ", ".join(json.dumps(v) for v in values)
    return CaseType("one of" if len(values) > 1 else "", "strings, each one of", convert, listing)


def filename():
    """Return the type of a file name: a non-empty string.

    Returns
    -------
    CaseType
    """
    def convert(value, dim):
        if not isinstance(value, str) or not value.strip():
            raise ValueError("")
        return value

    return CaseType("a file name (string)", "file names", convert)


def _length_text(length, dim):
    if length == "dim":
        return "2 or 3" if dim is None else str(dim)
    return str(length)


def _check_length(value, length, dim):
    if length == "dim":
        return len(value) in ((2, 3) if dim is None else (dim,))
    return len(value) == length


def vector(item, length="dim"):
    """Return the type of a list of ``length`` ``item`` values.

    Parameters
    ----------
    item : CaseType
        The type of each entry.
    length : int or "dim"
        Number of entries; ``"dim"``: as many as the space has dimensions.

    Returns
    -------
    CaseType
        Its values are tuples.
    """
    def convert(value, dim):
        if not isinstance(value, list) or not _check_length(value, length, dim):
            raise ValueError("")
        out = []
        for j, v in enumerate(value):
            try:
                out.append(item.check(v, dim))
            except ValueError as err:
                why = str(err).split("; ", 1)[1] if "; " in str(err) else ""
                raise ValueError(f"entry {j} is {render(v)}" + (f", {why}" if why else "")) \
                    from None
        return tuple(out)

    return CaseType("", "", convert, dim_describe=lambda dim: item.describe_plural(
        _length_text(length, dim)))


def one_of(*types):
    """Return a type that accepts what the first fitting of ``types`` accepts.

    Parameters
    ----------
    *types : CaseType
        The alternatives, tried in order.

    Returns
    -------
    CaseType
    """
    def convert(value, dim):
        for t in types:
            try:
                return t.check(value, dim)
            except ValueError:
                continue
        raise ValueError("")

    return CaseType("", "", convert, dim_describe=lambda dim: " or ".join(
        t.describe(dim) for t in types))


def points(min_count=1, length="dim"):
    """Return the type of a list of at least ``min_count`` points of ``length`` numbers.

    Parameters
    ----------
    min_count : int
        Fewest points.
    length : int or "dim"
        Coordinates per point; ``"dim"``: as many as the space has dimensions.

    Returns
    -------
    CaseType
        Its values are tuples of tuples of floats.
    """
    point = vector(number(), length)

    def convert(value, dim):
        if not isinstance(value, list) or len(value) < min_count:
            raise ValueError("")
        if dim is None and length == "dim" and value and isinstance(value[0], list):
            dim = len(value[0]) if len(value[0]) in (2, 3) else None
        out = []
        for j, p in enumerate(value):
            try:
                out.append(point.check(p, dim))
            except ValueError:
                raise ValueError(f"point {j} is {render(p)}") from None
        return tuple(out)

    def describe(dim):
        count = f"at least {min_count} points" if min_count > 1 else "points"
        return f"a list of {count} [{_length_text(length, dim)} numbers]"

    return CaseType("", "", convert, dim_describe=describe)


def index_list(lo=0):
    """Return the type of a list of distinct integers >= ``lo`` (e.g. point indices).

    Parameters
    ----------
    lo : int
        The smallest index allowed.

    Returns
    -------
    CaseType
    """
    def convert(value, dim):
        if not isinstance(value, list) or any(
                not isinstance(v, int) or isinstance(v, bool) or v < lo for v in value):
            raise ValueError("")
        if len(set(value)) != len(value):
            raise ValueError("an index is repeated")
        return tuple(int(v) for v in value)

    return CaseType(f"a list of integers >= {lo}", "", convert)


def _face_names(dim):
    names = ("i-", "i+", "j-", "j+", "k-", "k+")
    return names if dim is None or dim == 3 else names[:4]


def faces():
    """Return the type of ``"all"`` or a list of distinct lattice faces (``"i-"``, ...).

    Returns
    -------
    CaseType
    """
    def convert(value, dim):
        if value == "all":
            return "all"
        names = _face_names(dim)
        if not isinstance(value, list) or any(f not in names for f in value):
            raise ValueError("")
        if len(set(value)) != len(value):
            raise ValueError("a face is repeated")
        return tuple(value)

    def describe(dim):
        listing = ", ".join(json.dumps(f) for f in _face_names(dim))
        return f'"all" or a list of faces from {listing}'

    return CaseType("", "", convert, dim_describe=describe)


def _axis_names(dim):
    return _AXES if dim is None or dim == 3 else _AXES[:2]


def symmetry_planes():
    """Return the type of ``[axis, value]`` planes; axis ``"x"``, ``"y"``, ``"z"`` or 0, 1, 2.

    Returns
    -------
    CaseType
        Its values are tuples of ``(axis name, value)`` pairs.
    """
    def plane(value, dim):
        names = _axis_names(dim)
        if not (isinstance(value, list) and len(value) == 2 and _is_number(value[1])
                and math.isfinite(value[1])):
            raise ValueError("")
        axis = value[0]
        if isinstance(axis, int) and not isinstance(axis, bool) and 0 <= axis < len(names):
            axis = names[axis]
        if not isinstance(axis, str) or axis not in names:
            raise ValueError("")
        return (axis, float(value[1]))

    def convert(value, dim):
        if isinstance(value, list) and value and all(isinstance(v, list) for v in value):
            return tuple(plane(v, dim) for v in value)
        return (plane(value, dim),)

    def describe(dim):
        names = _axis_names(dim)
        listing = ", ".join(json.dumps(a) for a in names)
        numbers = ", ".join(str(i) for i in range(len(names)))
        return (f"[axis, value] with axis one of {listing} (or {numbers}), or a list of such "
                "planes")

    return CaseType("", "", convert, dim_describe=describe)
