"""Exact hypervolume of two- and three-objective point sets, and the boxes of what they miss.

The hypervolume of a set ``P`` (minimization) is the measure of the region dominated by ``P``
and bounded by a reference point ``r``. It is the quality measure of a Pareto front: it grows
when a point moves towards the ideal and when the front spreads. Two objectives: a sort and a
staircase sum. Three: a sweep along the third objective, slab by slab, each slab the
two-objective hypervolume of the points below it (exact, O(m^2 log m) for m points).

:func:`non_dominated_boxes` splits the complement -- the region below ``r`` that ``P`` does
not dominate -- into disjoint axis-aligned boxes. The hypervolume improvement of a new point
``y`` is the volume of the part of those boxes above ``y``, a sum over boxes of products of
one-dimensional lengths, which makes the expected hypervolume improvement exact
(:mod:`omffd.opt.hypervolume_improvement`).
"""

import numpy as np

from omffd.opt.dominance import non_dominated

__all__ = ["hypervolume", "hypervolume_2d", "non_dominated_boxes"]


def _check(f, ref, dims):
    f = np.asarray(f, dtype=float)
    ref = np.asarray(ref, dtype=float)
    if ref.ndim != 1 or ref.size not in dims:
        raise ValueError(f"`ref` must have shape (m,) with m in {dims}, got {ref.shape}.")
    if f.size == 0:
        f = f.reshape(0, ref.size)
    if f.ndim != 2 or f.shape[1] != ref.size:
        raise ValueError(f"`f` must have shape (n, {ref.size}), got {f.shape}.")
    if not np.all(np.isfinite(ref)):
        raise ValueError("`ref` must be finite.")
    return f, ref


def _staircase(f, ref):
    """Return the 2-D points of `f` below `ref` that no other dominates, sorted by f1."""
    f = f[np.all(np.isfinite(f), axis=1) & np.all(f < ref, axis=1)]
    if f.shape[0] == 0:
        return f
    f = f[np.lexsort((f[:, 1], f[:, 0]))]
    best = np.minimum.accumulate(f[:, 1])
    keep = np.r_[True, f[1:, 1] < best[:-1]]
    return f[keep]


def hypervolume_2d(f, ref):
    """Return the area dominated by the points `f` and bounded by `ref` (minimization).

    Parameters
    ----------
    f : (n, 2) array_like
        Objective values; points that do not strictly dominate `ref` contribute nothing.
    ref : (2,) array_like
        Reference point.

    Returns
    -------
    float
        The hypervolume, 0 for an empty set.

    Examples
    --------
    >>> hypervolume_2d([[0.0, 1.0], [1.0, 0.0]], [2.0, 2.0])
    3.0
    """
    f, ref = _check(f, ref, (2,))
    f = _staircase(f, ref)
    if f.shape[0] == 0:
        return 0.0
    widths = np.diff(np.r_[f[:, 0], ref[0]])
    return float(np.sum(widths * (ref[1] - f[:, 1])))


def hypervolume(f, ref):
    """Return the exact hypervolume of `f` bounded by `ref`, for 1, 2 or 3 objectives.

    Parameters
    ----------
    f : (n, m) array_like
        Objective values (minimized), ``m`` in 1, 2, 3; rows with a NaN or inf and rows that
        do not strictly dominate `ref` contribute nothing.
    ref : (m,) array_like
        Reference point.

    Returns
    -------
    float
        The measure of the region dominated by `f` and bounded by `ref`.

    Examples
    --------
    >>> hypervolume([[0.0, 0.0, 1.0], [1.0, 1.0, 0.0]], [2.0, 2.0, 2.0])  # 4 + 2 - 1
    5.0
    """
    f, ref = _check(f, ref, (1, 2, 3))
    m = ref.size
    f = f[np.all(np.isfinite(f), axis=1) & np.all(f < ref, axis=1)]
    if f.shape[0] == 0:
        return 0.0
    if m == 1:
        return float(ref[0] - f[:, 0].min())
    if m == 2:
        return hypervolume_2d(f, ref)
    f = f[np.argsort(f[:, 2], kind="stable")]
    heights = np.diff(np.r_[f[:, 2], ref[2]])
    total = 0.0
    for s in range(f.shape[0]):  # the slab above the s-th lowest point
        if heights[s] > 0:
            total += heights[s] * hypervolume_2d(f[: s + 1, :2], ref[:2])
    return float(total)


def _strips(front2, ref2):
    """Return the boxes (lower, upper) of the 2-D region below `ref2` not dominated."""
    p = _staircase(front2, ref2)
    a = np.r_[-np.inf, p[:, 0], ref2[0]]
    b = np.r_[ref2[1], p[:, 1]]
    lower = np.c_[a[:-1], np.full(b.size, -np.inf)]
    upper = np.c_[a[1:], b]
    keep = upper[:, 0] > lower[:, 0]
    return lower[keep], upper[keep]


def non_dominated_boxes(front, ref):
    """Split the region below `ref` not dominated by `front` into disjoint boxes.

    Parameters
    ----------
    front : (n, m) array_like
        Points (minimization), ``m`` = 2 or 3; dominated points, points with NaN and points
        not strictly below `ref` are ignored.
    ref : (m,) array_like
        Reference point.

    Returns
    -------
    lower, upper : (k, m) ndarray
        Corners of the boxes (``lower`` may hold ``-inf``); their union is
        ``{z <= ref : no point of front dominates z}`` up to a set of measure zero.

    Notes
    -----
    Two objectives give ``n + 1`` vertical strips. Three objectives give one layer of strips
    per slab between consecutive third objectives (at most ``(n + 1)(n + 2) / 2`` boxes).

    Examples
    --------
    >>> lo, up = non_dominated_boxes([[1.0, 1.0]], [2.0, 2.0])
    >>> lo.tolist(), up.tolist()
    ([[-inf, -inf], [1.0, -inf]], [[1.0, 2.0], [2.0, 1.0]])
    """
    f, ref = _check(front, ref, (2, 3))
    f = f[np.all(np.isfinite(f), axis=1) & np.all(f < ref, axis=1)]
    f = f[non_dominated(f)] if f.shape[0] else f
    if ref.size == 2:
        return _strips(f, ref)
    f = f[np.argsort(f[:, 2], kind="stable")]
    z = np.r_[-np.inf, f[:, 2], ref[2]]
    lowers, uppers = [], []
    for s in range(f.shape[0] + 1):  # slab z[s] <= f3 < z[s + 1], below it the first s points
        if z[s + 1] <= z[s]:
            continue
        lo, up = _strips(f[:s, :2], ref[:2])
        lowers.append(np.c_[lo, np.full(lo.shape[0], z[s])])
        uppers.append(np.c_[up, np.full(up.shape[0], z[s + 1])])
    return np.vstack(lowers), np.vstack(uppers)
