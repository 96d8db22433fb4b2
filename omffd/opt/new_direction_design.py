"""Axial points along the directions a finer level adds to the mapped coarser samples.

The samples a hierarchical run maps from a coarser level into a finer parameterization all lie
in the (affine) subspace of the coarser designs: the finer models learn nothing from them along
the new directions (e.g. the displacements of pilot points added at the finer level, away from
where the coarse deformation puts them). :func:`new_direction_design` spends a few of the finer
level's evaluations on an axial design around the best mapped sample along those directions,
so that the finer kriging sees how the responses change there before its first infill cycle.
"""

import numpy as np
from scipy.linalg import qr

from omffd._messages import plain

__all__ = ["is_step", "new_direction_design"]


def is_step(value):
    """Return whether `value` is a valid step of the design: a number in (0, 1], not a bool.

    The rule of ``HierarchicalOptimization(new_direction_step=...)`` and of
    ``WingBudget.new_direction_step``, which give their own errors.

    Parameters
    ----------
    value : object
        The step to check (a fraction of each variable's range).

    Returns
    -------
    bool

    Examples
    --------
    >>> is_step(0.1), is_step(1), is_step(0.0), is_step(True), is_step("0.1")
    (True, True, False, False, False)
    """
    return (isinstance(value, (float, int)) and not isinstance(value, bool)
            and 0.0 < value <= 1.0)


def new_direction_design(x, center, lower, upper, step, sides=2, n_new=None, rank_tol=1e-8):
    """Return axial points around `center` along the variables the samples `x` do not span.

    Parameters
    ----------
    x : (n, n_var) array_like
        The mapped samples (any scaling, e.g. the driver's scaled space).
    center : (n_var,) array_like
        The point the design is built around (e.g. the best mapped sample).
    lower, upper : (n_var,) array_like
        Bounds of the variables, in the scaling of `x`.
    step : float
        Distance of each axial point from `center`, as a fraction of the variable's range
        ``upper - lower``, in (0, 1].
    sides : {1, 2}
        Two points per new direction (``center -+ step``), or one, on the side with more room
        to its bound.
    n_new : int, optional
        Number of new directions, e.g. the finer level's variables less the coarser level's:
        those of the smallest singular values of the centred samples. Default: the
        singular values below ``rank_tol`` times the largest. Give it when the mapping is not
        linear (the mapped samples then lie on a curved subspace, of full rank).
    rank_tol : float
        Without `n_new`: singular values of the centred samples (in the unit cube of the
        bounds) below ``rank_tol`` times the largest count as zero.

    Returns
    -------
    (m, n_var) ndarray
        The axial points, inside the bounds, in the order of the new variables (most outside
        the samples' span first) and, with two sides, minus before plus. ``m`` is ``sides``
        times the number of new directions, fewer where `center` lies on a bound (a point
        clipped back onto `center` is dropped); none when the samples span every direction.

    Notes
    -----
    The samples span the subspace of their centred values in the unit cube of the bounds
    (a singular value decomposition); its orthogonal complement, of dimension ``k = n_var -
    rank`` (or `n_new`: the directions of the `n_new` smallest singular values), holds the
    directions they know nothing along. The design moves ``k`` single variables -- those with
    the largest part in the complement, chosen by a QR decomposition with column pivoting of
    its basis, so that they are independent of the span and of each other -- rather than
    along the complement's oblique basis vectors, which stay inside the bounds less often.
    For a pilot-point refinement these are the coordinates of the added pilots.

    Examples
    --------
    Samples of ``(a, b, (a + b) / 2)`` (a third variable interpolated from two coarse ones):
    the new direction is one of the three, here the third.

    >>> rng = np.random.default_rng(0)
    >>> ab = rng.random((10, 2))
    >>> x = np.c_[ab, ab.mean(axis=1)]
    >>> new_direction_design(x, x[0], np.zeros(3), np.ones(3), 0.1).round(3).tolist()
    [[0.637, 0.27, 0.353], [0.637, 0.27, 0.553]]
    """
    x = np.atleast_2d(np.asarray(x, dtype=float))
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    center = np.asarray(center, dtype=float)
    n_var = x.shape[1]
    if lower.shape != (n_var,) or upper.shape != (n_var,) or not np.all(upper > lower):
        raise ValueError(f"`lower` and `upper` must have shape ({n_var},) with lower < upper.")
    if center.shape != (n_var,):
        raise ValueError(f"`center` must have shape ({n_var},), got {center.shape}.")
    if not (isinstance(step, (float, int)) and 0.0 < step <= 1.0):
        raise ValueError(f"`step` must be a number in (0, 1], got {plain(step)}.")
    if sides not in (1, 2):
        raise ValueError(f"`sides` must be 1 or 2, got {plain(sides)}.")
    span = upper - lower
    u = (x - lower) / span
    uc = np.clip((center - lower) / span, 0.0, 1.0)
    _, sv, vt = np.linalg.svd(u - u.mean(axis=0), full_matrices=True)
    if n_new is None:
        k = n_var - int(np.sum(sv > rank_tol * max(sv.max(initial=0.0), 1e-300)))
    elif isinstance(n_new, (int, np.integer)) and 0 <= n_new <= n_var:
        k = int(n_new)
    else:
        raise ValueError(f"`n_new` must be an integer in [0, {n_var}], got {plain(n_new)}.")
    rank = n_var - k
    if k == 0:
        return np.zeros((0, n_var))
    _, _, piv = qr(vt[rank:], pivoting=True, mode="economic")
    base, pts = np.clip(center, lower, upper), []
    for j in piv[:k]:
        moves = [-step, step] if sides == 2 else [step if 1.0 - uc[j] >= uc[j] else -step]
        for d in moves:
            p = base.copy()  # the other variables exactly those of `center`
            p[j] = np.clip(lower[j] + (uc[j] + d) * span[j], lower[j], upper[j])
            if p[j] != base[j]:
                pts.append(p)
    return np.array(pts).reshape(-1, n_var)
