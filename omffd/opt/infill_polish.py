"""Polish of the infill points: SLSQP on the criteria of the infill search from its best members.

:func:`polish_infill` is the local part of :func:`omffd.opt.infill.infill_search` (its
``n_polish``): the least predicted objective under the predicted constraints, polished by
SLSQP (:func:`~omffd.opt.local_search.local_minimize`) from the two front points of least
predicted objective and the best sample, and the largest ``log EI`` (plus ``log PoF``)
polished from the population members of largest EI (a multistart as in egobox). Both reach
bounds and constraint boundaries exactly, which NSGA-II's points only approach.
"""

import numpy as np

from omffd._messages import plain
from omffd.opt.candidates import pick_candidates
from omffd.opt.dominance import constraint_violation
from omffd.opt.local_search import local_minimize

__all__ = ["polish_infill"]

#: Constraint value (scaled) accepted at the end of a polish, which ends on the boundary.
_POLISH_TOL = 1e-8


def polish_infill(objectives, res, order, initial_population, n_polish, lower, upper, taken_u,
                  min_distance, batch_size, box, derivatives=None, first_point="mean"):
    """Return the polished least-mean and largest-EI points, and the best log EI polished.

    Parameters
    ----------
    objectives : callable
        ``objectives(x) -> (f, g)`` of the infill search, shapes (n, 2) and (n, n_g):
        criterion 0 the predicted mean, 1 ``-log EI``; feasible where ``g <= 0``.
    res : NSGA2Result
        The search's final population (``x``, ``f``, ``g``).
    order : (n_front,) ndarray of int
        The front's members by increasing predicted mean.
    initial_population : (p, n_var) array_like or None
        The population seeds; its first point (the best sample) is a start of the mean.
    n_polish : int
        Starts of the log-EI polish (population members of largest EI); 0: no polish.
    lower, upper : (n_var,) ndarray
        Bounds of the design space (the unit cube's).
    taken_u : (m, n_var) ndarray
        Existing samples in the unit cube; a polished point keeps `min_distance` from them.
    min_distance : float
        Smallest distance (unit cube) to a sample and between the polished points.
    batch_size : int
        Points of the batch: the mean and the EI are both polished from 2 on, only the
        criterion of `first_point` for a batch of one.
    box : (ndarray, ndarray)
        Corners of the box searched (the bounds or a trust region).
    derivatives : callable, optional
        ``j -> gradient(x) -> (obj, g, dobj, dg)`` of criterion ``j``, the exact derivatives
        (None: SLSQP takes forward differences).
    first_point : {"mean", "ei"}
        The criterion of the first point: the least predicted mean, or the largest log EI.

    Returns
    -------
    points : (k, n_var) ndarray
        k = 0 to 2 polished feasible points, the criterion of `first_point` first.
    best_lei : float
        Best log EI among the feasible EI-polished points (-inf if none).

    Examples
    --------
    >>> from omffd.opt.genetic_algorithm import nsga2
    >>> def objectives(x):  # mean (x - 0.3)^2, EI largest at 0.3: no constraint
    ...     m = np.sum((x - 0.3) ** 2, axis=1)
    ...     return np.c_[m, m], np.zeros((x.shape[0], 0))
    >>> lo, hi = np.zeros(2), np.ones(2)
    >>> res = nsga2(objectives, lo, hi, pop_size=8, n_generations=3, seed=0)
    >>> order = np.argsort(res.f[:, 0])
    >>> pts, _ = polish_infill(objectives, res, order, None, 3, lo, hi, np.zeros((0, 2)),
    ...                        1e-3, 1, (lo, hi), first_point="ei")
    >>> pts.shape, np.round(pts[0], 4).tolist()
    ((1, 2), [0.3, 0.3])
    """
    if first_point not in ("mean", "ei"):
        raise ValueError(f"`first_point` must be 'mean' or 'ei', got {plain(first_point)}.")
    empty = np.zeros((0, lower.size))
    if not n_polish or order.size == 0:
        return empty, -np.inf
    span = upper - lower
    starts = [res.x[order[:2]]]
    if initial_population is not None and len(initial_population):
        starts.append(np.asarray(initial_population, dtype=float)[:1])
    viol = constraint_violation(res.g)
    runs = [(0, np.vstack(starts)), (1, res.x[np.lexsort((res.f[:, 1], viol))[:n_polish]])]
    if first_point == "ei":
        runs = runs[::-1]
    runs = runs[: 2 if batch_size >= 2 else 1]
    picked, best_lei = [], -np.inf
    for j, x0 in runs:
        def crit(x, j=j):
            f, g = objectives(x)
            return f[:, j], g

        x, obj, g, _ = local_minimize(crit, np.clip(x0, *box), *box, max_iter=30,
                                      gradient=None if derivatives is None else derivatives(j))
        ok = np.all(g <= _POLISH_TOL, axis=1)
        if j == 1 and ok.any():
            best_lei = max(best_lei, float(-obj[ok].min()))
        rank = np.lexsort((obj, ~ok))
        already = np.vstack([taken_u] + [(p[None] - lower) / span for p in picked])
        pick = pick_candidates(rank, (x - lower) / span, already, 1, min_distance, spread=False)
        if pick and ok[pick[0]]:
            picked.append(x[pick[0]])
    return (np.array(picked) if picked else empty), best_lei
