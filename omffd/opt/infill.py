"""Infill search of the surrogate-based optimization (Sec. V.A and Fig. 18 of the seed paper).

New sample points are found by a multi-objective search over the kriging models: NSGA-II
minimizes the predicted objective and maximizes the expected improvement (EI) at once, with the
constraints taken from the kriging predictions of the constraints. Minimizing the prediction
drives the search towards the promising regions where the steep, narrow peaks of EI are, which
a single-objective EI maximization finds hard to locate. A batch of ``k`` points is then taken
spread along the resulting Pareto front, away from the existing samples.
"""

from dataclasses import dataclass

import numpy as np

from omffd.opt.acquisition import log_expected_improvement, log_probability_of_feasibility
from omffd.opt.dominance import constraint_violation
from omffd.opt.genetic_algorithm import nsga2

__all__ = ["InfillResult", "infill_search"]

_LOG_FLOOR = -1e6


@dataclass(frozen=True)
class InfillResult:
    """Outcome of one infill search.

    Attributes
    ----------
    x : (k, n_var) ndarray
        The new points to evaluate (possibly fewer than the batch size requested).
    front_x : (n_front, n_var) ndarray
        The Pareto front of (predicted objective, EI) found by NSGA-II.
    front_mean : (n_front,) ndarray
        Predicted objective on the front.
    front_ei : (n_front,) ndarray
        Expected improvement on the front (times the probability of feasibility in ``"pof"``
        constraint mode).
    max_ei : float
        Largest EI found.
    """

    x: np.ndarray
    front_x: np.ndarray
    front_mean: np.ndarray
    front_ei: np.ndarray
    max_ei: float


def _min_dist(a, b):
    """Distance of each row of `a` to its nearest row of `b` (inf if `b` is empty)."""
    if b.shape[0] == 0:
        return np.full(a.shape[0], np.inf)
    d2 = np.sum(a**2, 1)[:, None] + np.sum(b**2, 1)[None, :] - 2.0 * a @ b.T
    return np.sqrt(np.maximum(d2.min(axis=1), 0.0))


def _spread_pick(order, cand_u, taken_u, k, min_distance, spread=True):
    """Take up to `k` candidates of `order` (evenly spaced in it if `spread`), no duplicates."""
    picked = []
    n = len(order)
    if n == 0 or k == 0:
        return picked
    sequence = list(range(n))
    if spread:
        targets = np.unique(np.round(np.linspace(0, n - 1, min(k, n))).astype(int)).tolist()
        sequence = targets + [i for i in range(n) if i not in set(targets)]
    taken = taken_u.copy()
    for i in sequence:
        if len(picked) == k:
            break
        u = cand_u[order[i]][None]
        if _min_dist(u, taken)[0] > min_distance:
            picked.append(order[i])
            taken = np.vstack([taken, u])
    return picked


def infill_search(predict, lower, upper, f_min, x_samples, batch_size, con_lower=None,
                  con_upper=None, constraint_mode="mean", pof_min=0.1, x_failed=None,
                  failure_radius=0.05, min_distance=1e-3, pop_size=100, n_generations=100,
                  seed=None, initial_population=None):
    """Find a batch of new sample points by NSGA-II over (predicted objective, EI).

    Parameters
    ----------
    predict : callable
        ``predict(x) -> (f_mean, f_std, c_mean, c_std)`` for ``x`` of shape (n, n_var), with
        shapes (n,), (n,), (n, n_con), (n, n_con): kriging predictions of the objective and
        of the constraints.
    lower, upper : (n_var,) array_like
        Bounds of the design space.
    f_min : float
        Best (feasible) objective sampled so far, the EI threshold.
    x_samples : (n, n_var) array_like
        Existing samples, which new points must not duplicate.
    batch_size : int
        Number of new points ``k``.
    con_lower, con_upper : (n_con,) array_like, optional
        Feasible interval of each constraint (``-inf``/``inf`` for one-sided constraints).
    constraint_mode : {"mean", "pof"}
        ``"mean"``: constraints on the predicted values, ``lower <= c_mean <= upper``.
        ``"pof"``: the EI objective is multiplied by the probability of feasibility (PoF) and
        points of PoF below `pof_min` are infeasible.
    pof_min : float
        Smallest PoF accepted in ``"pof"`` mode.
    x_failed : (m, n_var) array_like, optional
        Points whose evaluation failed; a ball of radius `failure_radius` (in the unit cube of
        the design space) around each is excluded from the search.
    failure_radius, min_distance : float
        Radius of the excluded balls and smallest distance to an existing sample, both in the
        unit cube of the design space.
    pop_size, n_generations : int
        NSGA-II settings.
    seed : int or numpy.random.Generator, optional
        Random seed.
    initial_population : (p, n_var) array_like, optional
        Points seeding the NSGA-II population (e.g. the best samples).

    Returns
    -------
    InfillResult
        The batch and the front of the search.
    """
    lower = np.asarray(lower, dtype=float)
    upper = np.asarray(upper, dtype=float)
    span = upper - lower
    if constraint_mode not in ("mean", "pof"):
        raise ValueError(f"`constraint_mode` must be 'mean' or 'pof', got {constraint_mode!r}.")
    if not isinstance(batch_size, (int, np.integer)) or batch_size < 1:
        raise ValueError(f"`batch_size` must be an integer >= 1, got {batch_size!r}.")
    x_samples = np.asarray(x_samples, dtype=float).reshape(-1, lower.size)
    x_failed = (np.zeros((0, lower.size)) if x_failed is None
                else np.asarray(x_failed, dtype=float).reshape(-1, lower.size))
    u_failed = (x_failed - lower) / span
    log_pof_min = np.log(pof_min)

    def objectives(x):
        fm, fs, cm, cs = predict(x)
        lei = log_expected_improvement(fm, fs, f_min)
        cols = []
        if cm.shape[1]:
            if constraint_mode == "mean":
                cols.append(np.maximum(con_lower - cm, cm - con_upper))
            else:
                lpof = log_probability_of_feasibility(cm, cs, con_lower, con_upper).sum(axis=1)
                lei = lei + lpof
                cols.append((log_pof_min - lpof)[:, None])
        if u_failed.shape[0]:
            cols.append((failure_radius - _min_dist((x - lower) / span, u_failed))[:, None])
        g = np.hstack(cols) if cols else np.zeros((x.shape[0], 0))
        return np.c_[fm, -np.maximum(lei, _LOG_FLOOR)], g

    res = nsga2(objectives, lower, upper, pop_size=pop_size, n_generations=n_generations,
                seed=seed, initial_population=initial_population)
    cand_u = (res.x - lower) / span
    taken_u = (x_samples - lower) / span
    front = np.flatnonzero(res.front_mask)
    if front.size == 0:  # nothing feasible: the least violating first front
        front = np.flatnonzero(res.rank == 0)
    order = front[np.argsort(res.f[front, 0], kind="stable")]
    picked = _spread_pick(order, cand_u, taken_u, batch_size, min_distance)
    if len(picked) < batch_size:  # fill from the rest of the population, best rank first
        already = np.vstack([taken_u, cand_u[picked]]) if picked else taken_u
        others = np.setdiff1d(np.arange(res.x.shape[0]), picked)
        others = others[np.lexsort((res.f[others, 0], res.rank[others]))]
        picked += _spread_pick(others, cand_u, already, batch_size - len(picked), min_distance,
                               spread=False)
    if len(picked) < batch_size:  # collapsed population: best EI among random points
        rng = np.random.default_rng(seed)
        xr = lower + rng.random((20 * pop_size, lower.size)) * span
        fr, gr = objectives(xr)
        ur = (xr - lower) / span
        already = np.vstack([taken_u, cand_u[picked]]) if picked else taken_u
        order_r = np.lexsort((fr[:, 1], constraint_violation(gr)))
        extra = _spread_pick(order_r, ur, already, batch_size - len(picked), min_distance,
                             spread=False)
        cand_u = np.vstack([cand_u, ur[extra]])
        x_new = np.vstack([res.x[picked], xr[extra]])
    else:
        x_new = res.x[picked]
    feasible = np.flatnonzero(res.feasible)
    max_ei = float(np.exp(-res.f[feasible, 1].min())) if feasible.size else 0.0
    return InfillResult(
        x=x_new,
        front_x=res.x[order], front_mean=res.f[order, 0], front_ei=np.exp(-res.f[order, 1]),
        max_ei=max_ei,
    )
