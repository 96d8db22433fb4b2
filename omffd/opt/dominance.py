"""Pareto dominance: constraint violation, non-dominated sorting and crowding distance.

The building blocks of NSGA-II (Deb et al., 2002) and of the Pareto fronts of
:class:`omffd.opt.surrogate_driver.SurrogateDriver`. All objectives are minimized and a
constraint ``g`` is satisfied when ``g <= 0``.
"""

import numpy as np

__all__ = [
    "compromise_index",
    "constraint_violation",
    "crowding_distance",
    "fast_non_dominated_sort",
    "non_dominated",
    "pareto_indices",
]


def constraint_violation(g):
    """Return the total constraint violation ``sum(max(g, 0))`` of each point.

    Parameters
    ----------
    g : (n, n_con) array_like
        Constraint values, satisfied where ``g <= 0``. ``n_con`` may be 0.

    Returns
    -------
    (n,) ndarray
        Zero for feasible points, positive otherwise; NaN constraints count as infinite.

    Examples
    --------
    >>> constraint_violation([[-1.0, 0.5], [0.0, 0.0], [np.nan, -1.0]]).tolist()
    [0.5, 0.0, inf]
    """
    g = np.asarray(g, dtype=float)
    if g.ndim != 2:
        raise ValueError(f"`g` must be a 2-dimensional array, got shape {g.shape}.")
    g = np.where(np.isnan(g), np.inf, g)
    return np.maximum(g, 0.0).sum(axis=1)


def _domination_matrix(f, cv):
    """Return ``D[i, j] = True`` where point ``i`` constraint-dominates point ``j``.

    One (n, n) comparison per objective (no (n, n, n_obj) temporaries).
    """
    n = f.shape[0]
    le, lt = np.ones((n, n), dtype=bool), np.zeros((n, n), dtype=bool)
    for col in f.T:
        le &= col[:, None] <= col[None, :]
        lt |= col[:, None] < col[None, :]
    pareto = le & lt
    feas = cv == 0.0
    both = feas[:, None] & feas[None, :]
    return np.where(both, pareto, cv[:, None] < cv[None, :])


def fast_non_dominated_sort(f, cv=None):
    """Rank points by non-domination (Deb's constraint domination when `cv` is given).

    Parameters
    ----------
    f : (n, n_obj) array_like
        Objective values (minimized).
    cv : (n,) array_like, optional
        Total constraint violation, 0 for feasible points. A feasible point dominates an
        infeasible one, and of two infeasible points the one of smaller violation dominates.

    Returns
    -------
    (n,) ndarray of int
        Front index of each point, 0 for the non-dominated front.

    Examples
    --------
    >>> fast_non_dominated_sort([[0, 1], [1, 0], [1, 1]]).tolist()
    [0, 0, 1]
    """
    f = np.asarray(f, dtype=float)
    if f.ndim != 2:
        raise ValueError(f"`f` must be a 2-dimensional array, got shape {f.shape}.")
    n = f.shape[0]
    cv = np.zeros(n) if cv is None else np.asarray(cv, dtype=float)
    if cv.shape != (n,):
        raise ValueError(f"`cv` must have shape ({n},), got {cv.shape}.")
    f = np.where(np.isnan(f), np.inf, f)
    if f.shape[1] == 1:
        return _single_objective_ranks(f[:, 0], cv)
    dom = _domination_matrix(f, cv)
    count = dom.sum(axis=0)
    rank = np.full(n, -1, dtype=int)
    remaining = np.ones(n, dtype=bool)
    level = 0
    while remaining.any():
        front = remaining & (count == 0)
        if not front.any():  # only possible with ties in inf/NaN values
            front = remaining
        rank[front] = level
        remaining &= ~front
        count = count - dom[front].sum(axis=0)
        level += 1
    return rank


def _single_objective_ranks(f, cv):
    """Ranks of :func:`fast_non_dominated_sort` for one objective, without the domination.

    With one objective a feasible point dominates exactly the feasible points of larger
    value and every infeasible one, and an infeasible point those of larger violation: the
    feasible points rank by their distinct values, the infeasible ones after them by their
    distinct violations.
    """
    rank = np.empty(f.size, dtype=int)
    feas = cv == 0.0
    _, rank[feas] = np.unique(f[feas], return_inverse=True)
    n_feas_ranks = rank[feas].max() + 1 if feas.any() else 0
    _, inv = np.unique(cv[~feas], return_inverse=True)
    rank[~feas] = n_feas_ranks + inv
    return rank


def crowding_distance(f, groups=None):
    """Return the crowding distance of each point of one front (or of each of several).

    Parameters
    ----------
    f : (n, n_obj) array_like
        Objective values of the points of a single front.
    groups : (n,) array_like of int, optional
        Front of each point (e.g. the ranks of :func:`fast_non_dominated_sort`): the
        distance of each point is then taken within its front, as if each front were passed
        alone, in one vectorized pass.

    Returns
    -------
    (n,) ndarray
        Sum over objectives of the normalized side lengths of the cuboid around each point;
        the extreme points of every objective get ``inf``.

    Examples
    --------
    >>> crowding_distance([[0.0, 1.0], [0.25, 0.5], [1.0, 0.0]]).tolist()  # the ends get inf
    [inf, 2.0, inf]
    >>> crowding_distance([[0.0], [0.5], [2.0], [1.0]], groups=[0, 0, 0, 1]).tolist()
    [inf, 1.0, inf, inf]
    """
    f = np.asarray(f, dtype=float)
    if f.ndim != 2:
        raise ValueError(f"`f` must be a 2-dimensional array, got shape {f.shape}.")
    n, m = f.shape
    groups = np.zeros(n, dtype=int) if groups is None else np.asarray(groups).reshape(-1)
    if groups.shape != (n,):
        raise ValueError(f"`groups` must have shape ({n},), got {groups.shape}.")
    dist = np.zeros(n)
    for k in range(m):
        order = np.lexsort((f[:, k], groups))  # by front, then by objective k (stable)
        fk, gk = f[order, k], groups[order]
        first = np.r_[True, gk[1:] != gk[:-1]]
        last = np.r_[gk[1:] != gk[:-1], True]
        start = np.maximum.accumulate(np.where(first, np.arange(n), 0))
        end = np.minimum.accumulate(np.where(last, np.arange(n), n)[::-1])[::-1]
        inner = ~(first | last)
        i = np.flatnonzero(inner)
        with np.errstate(invalid="ignore"):  # inf - inf: no spread, skipped below
            span = fk[end[i]] - fk[start[i]]
        use = (span > 0) & np.isfinite(span)
        dist[order[i[use]]] += (fk[i[use] + 1] - fk[i[use] - 1]) / span[use]
        dist[order[first | last]] = np.inf
    return dist




def non_dominated(f):
    """Return the mask of the points of `f` that no other point dominates (minimization).

    Parameters
    ----------
    f : (n, n_obj) array_like
        Objective values; rows with a NaN are never non-dominated.

    Returns
    -------
    (n,) ndarray of bool
        True for the non-dominated points. Of several equal points, only the first is kept.

    Examples
    --------
    >>> non_dominated([[0, 1], [1, 0], [1, 1], [0, 1]]).tolist()
    [True, True, False, False]
    """
    f = np.asarray(f, dtype=float)
    if f.ndim != 2:
        raise ValueError(f"`f` must be a 2-dimensional array, got shape {f.shape}.")
    ok = ~np.any(np.isnan(f), axis=1)
    fo = np.where(ok[:, None], f, np.inf)
    le = np.all(fo[:, None, :] <= fo[None, :, :], axis=2)
    lt = np.any(fo[:, None, :] < fo[None, :, :], axis=2)
    dominated = np.any(le & lt, axis=0)
    equal = le & le.T
    earlier_copy = np.any(np.triu(equal, k=1), axis=0)
    return ok & ~dominated & ~earlier_copy


def pareto_indices(f, mask=None):
    """Return the indices of the non-dominated rows of `f` among `mask`, by first objective.

    Parameters
    ----------
    f : (n, n_obj) array_like
        Objective values (minimized).
    mask : (n,) array_like of bool, optional
        Rows allowed (e.g. the feasible samples); default all.

    Returns
    -------
    (p,) ndarray of int
        Indices of the Pareto set, sorted by the first objective (copies kept once).

    Examples
    --------
    >>> f = [[1.0, 0.0], [2.0, 2.0], [0.0, 1.0], [0.5, 0.5]]
    >>> pareto_indices(f).tolist(), pareto_indices(f, [True, True, False, False]).tolist()
    ([2, 3, 0], [0])
    """
    f = np.asarray(f, dtype=float)
    if f.ndim != 2:
        raise ValueError(f"`f` must be a 2-dimensional array, got shape {f.shape}.")
    idx = np.arange(f.shape[0]) if mask is None else np.flatnonzero(mask)
    idx = idx[non_dominated(f[idx])] if idx.size else idx
    return idx[np.lexsort(f[idx].T[::-1])] if idx.size else idx


def compromise_index(f):
    """Return the row of `f` nearest the ideal point once each objective is scaled to [0, 1].

    Parameters
    ----------
    f : (p, n_obj) array_like
        Objectives of a Pareto set (at least one row).

    Returns
    -------
    int
        Index of the compromise (knee) design: least Euclidean distance to the ideal point
        (the minimum of each objective) after dividing each objective by its range.

    Examples
    --------
    >>> compromise_index([[0.0, 1.0], [0.4, 0.4], [1.0, 0.0]])
    1
    """
    f = np.asarray(f, dtype=float)
    if f.ndim != 2 or f.shape[0] == 0:
        raise ValueError(f"`f` must have shape (p, n_obj) with p >= 1, got {f.shape}.")
    span = np.ptp(f, axis=0)
    u = (f - f.min(axis=0)) / np.where(span > 0, span, 1.0)
    return int(np.argmin(np.sum(u**2, axis=1)))
