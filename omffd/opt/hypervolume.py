"""Exact hypervolume of a two-objective point set.

The hypervolume (the area dominated by a front and bounded by a reference point) is the
quality measure used to compare :func:`omffd.opt.genetic_algorithm.nsga2` with other multi-objective
optimizers.
"""

import numpy as np

__all__ = ["hypervolume_2d"]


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
    f = np.asarray(f, dtype=float)
    ref = np.asarray(ref, dtype=float)
    if f.ndim != 2 or f.shape[1] != 2:
        raise ValueError(f"`f` must have shape (n, 2), got {f.shape}.")
    if ref.shape != (2,):
        raise ValueError(f"`ref` must have shape (2,), got {ref.shape}.")
    f = f[np.all(np.isfinite(f), axis=1) & np.all(f < ref, axis=1)]
    if f.size == 0:
        return 0.0
    f = f[np.lexsort((f[:, 1], f[:, 0]))]
    # keep the staircase of points whose f2 is below every earlier f2
    best = np.minimum.accumulate(f[:, 1])
    keep = np.r_[True, f[1:, 1] < best[:-1]]
    f = f[keep]
    widths = np.diff(np.r_[f[:, 0], ref[0]])
    return float(np.sum(widths * (ref[1] - f[:, 1])))
