"""Infill search of the surrogate-based optimization (Sec. V.A and Fig. 18 of the seed paper).

New sample points are found by a multi-objective search over the kriging models: NSGA-II
minimizes the predicted objective and maximizes the expected improvement (EI) at once, with the
constraints taken from the kriging predictions of the constraints. Minimizing the prediction
drives the search towards the promising regions where the steep, narrow peaks of EI are, which
a single-objective EI maximization finds hard to locate. The first point of a batch is the
front's point of least predicted objective; the others are chosen by the kriging believer
(each has the least predicted objective among the points whose uncertainty the batch does not
already resolve, or the largest EI once the batch so far is taken as observed at its
predicted values, optionally a floor distance from the batch) or, without a believer, spread
along the front; none duplicates a sample.
"""

from dataclasses import dataclass

import numpy as np

from omffd._messages import plain
from omffd.opt.acquisition import (
    log_expected_improvement,
    log_expected_improvement_gradient,
    log_probability_of_feasibility,
    log_probability_of_feasibility_gradient,
)
from omffd.opt.candidates import infill_constraints, nearest_distance, pick_candidates
from omffd.opt.genetic_algorithm import nsga2
from omffd.opt.infill_batch import grow_batch, random_fill, search_settings
from omffd.opt.infill_polish import polish_infill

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

    Examples
    --------
    >>> def predict(x):  # a stand-in for kriging: mean |x - 0.3|^2, spread 0.1, no constraint
    ...     n, none = x.shape[0], np.zeros((x.shape[0], 0))
    ...     return np.sum((x - 0.3) ** 2, axis=1), np.full(n, 0.1), none, none
    >>> res = infill_search(predict, [0.0, 0.0], [1.0, 1.0], 0.05, np.eye(2), 2, pop_size=8,
    ...                     n_generations=4, seed=0)
    >>> isinstance(res, InfillResult), res.x.shape, res.front_x.shape[0] == res.front_ei.size
    (True, (2, 2), True)
    """

    x: np.ndarray
    front_x: np.ndarray
    front_mean: np.ndarray
    front_ei: np.ndarray
    max_ei: float


def _objectives(predict, f_min, con_lower, con_upper, constraint_mode, pof_min, lower, span,
                u_failed, failure_radius, margin=0.0):
    """Return ``objectives(x) -> (f, g)``: f = (mean, -log EI) and the infill constraints.

    With `margin` in ``"mean"`` mode a predicted constraint must lie `margin` standard
    deviations inside its interval (``lower <= mean - margin std``, ``mean + margin std <=
    upper``).
    """
    args = (con_lower, con_upper, constraint_mode, pof_min, lower, span, u_failed,
            failure_radius)

    def objectives(x):
        fm, fs, cm, cs = predict(x)
        g, log_pof = infill_constraints(x, cm, cs, *args)
        if margin and constraint_mode == "mean" and cm.shape[1]:
            g_lo, _ = infill_constraints(x, cm - margin * cs, cs, *args)
            g_hi, _ = infill_constraints(x, cm + margin * cs, cs, *args)
            g = np.maximum(g_lo, g_hi)
        lei = log_expected_improvement(fm, fs, f_min) + log_pof
        return np.c_[fm, -np.maximum(lei, _LOG_FLOOR)], g

    return objectives


def _criterion_derivatives(predict_derivatives, f_min, con_lower, con_upper, constraint_mode,
                           pof_min, lower, span, u_failed, failure_radius, margin=0.0):
    """Return ``j -> gradient(x) -> (obj, g, dobj, dg)`` of the criteria of `_objectives`.

    Criterion 0 is the predicted mean, 1 ``-log EI`` (floored; plus ``log PoF`` in
    ``"pof"`` mode); ``g`` their infill constraints: in ``"mean"`` mode the active side of
    each interval, `margin` standard deviations inside it, in ``"pof"`` mode ``log pof_min -
    log PoF``; and the failure balls. None without `predict_derivatives` (the polish then
    takes forward differences).
    """
    if predict_derivatives is None:
        return None
    pof = constraint_mode == "pof"

    def log_pof(cm, cs, dcm, dcs):
        """Return the summed log PoF of the constraints (n,) and its x-gradient (n, n_var)."""
        lp = log_probability_of_feasibility(cm, cs, con_lower, con_upper).sum(axis=1)
        dm, ds = log_probability_of_feasibility_gradient(cm, cs, con_lower, con_upper)
        return lp, np.einsum("nc,ncv->nv", dm, dcm) + np.einsum("nc,ncv->nv", ds, dcs)

    def constraints(x, cm, cs, dcm, dcs):
        n = x.shape[0]
        cols, dcols = [np.zeros((n, 0))], [np.zeros((n, 0, x.shape[1]))]
        if cm.shape[1] and pof:
            lp, dlp = log_pof(cm, cs, dcm, dcs)
            cols.append((np.log(pof_min) - lp)[:, None])
            dcols.append(-dlp[:, None, :])
        elif cm.shape[1]:
            lo, hi = con_lower - cm + margin * cs, cm + margin * cs - con_upper
            use_hi = hi >= lo
            cols.append(np.where(use_hi, hi, lo))
            dcols.append(np.where(use_hi[..., None], dcm, -dcm) + margin * dcs)
        if u_failed.shape[0]:
            diff = (x - lower) / span
            diff = diff[:, None, :] - u_failed[None, :, :]
            dist = np.linalg.norm(diff, axis=2)
            k = np.argmin(dist, axis=1)
            near, d_near = dist[np.arange(n), k], diff[np.arange(n), k]
            cols.append((failure_radius - near)[:, None])
            dcols.append((-d_near / np.maximum(near, 1e-300)[:, None] / span)[:, None, :])
        return np.hstack(cols), np.concatenate(dcols, axis=1)

    def derivatives(j):
        def gradient(x):
            fm, fs, cm, cs, dfm, dfs, dcm, dcs = predict_derivatives(x)
            g, dg = constraints(x, cm, cs, dcm, dcs)
            if j == 0:
                return fm, g, dfm, dg
            lei = log_expected_improvement(fm, fs, f_min)
            dm, ds = log_expected_improvement_gradient(fm, fs, f_min)
            dlei = dm[:, None] * dfm + ds[:, None] * dfs
            if pof and cm.shape[1]:
                lp, dlp = log_pof(cm, cs, dcm, dcs)
                lei, dlei = lei + lp, dlei + dlp
            dlei = np.where((lei > _LOG_FLOOR)[:, None], dlei, 0.0)
            return -np.maximum(lei, _LOG_FLOOR), g, -dlei, dg

        return gradient

    return derivatives


def infill_search(predict, lower, upper, f_min, x_samples, batch_size, con_lower=None,
                  con_upper=None, constraint_mode="mean", pof_min=0.1, x_failed=None,
                  failure_radius=0.05, min_distance=1e-3, pop_size=100, n_generations=100,
                  seed=None, initial_population=None, believe=None, believer_std_ratio=0.3,
                  n_polish=0, believer_rule="mean", batch_floor=0.0, search_box=None,
                  predict_derivatives=None, first_point="mean", polish_margin=1.0):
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
    believe : callable, optional
        ``believe(x_batch) -> predict_b``: the prediction after the points ``x_batch`` are
        "observed" at their predicted means (kriging believer: same means, smaller standard
        deviations near them). Given, the first point is the front's point of best
        predicted objective (the point of a batch of one), and every further point is
        chosen by `believer_rule` among the points the batch does not already explain (a
        search of ``n_generations // 2`` generations seeded by the last population). Not
        given, the batch is spread evenly along the front.
    believer_std_ratio : float
        ``believer_rule="mean"``: a further point keeps at least this fraction of its
        standard deviation once the batch is believed; 0 lets the batch cluster, 1 keeps it
        away from any correlated point.
    believer_rule : {"mean", "ei"}
        ``"mean"``: a further point has the least predicted objective among the points that
        keep `believer_std_ratio` of their standard deviation. ``"ei"``: it has the largest
        believed log EI (plus log PoF: the EI of the believed standard deviations, so a
        point correlated with the batch is worth little).
    batch_floor : float
        Smallest distance (unit cube) of a further point to every batch point (0: none;
        ``"ei"`` keeps its points apart through the believed standard deviations alone only
        with a floor above 0).
    search_box : ((n_var,) array_like, (n_var,) array_like), optional
        Lower and upper corners of a box inside the bounds to which the search is limited
        (a trust region, :class:`omffd.opt.trust_region.TrustRegion`); distances stay
        measured in the unit cube of `lower`, `upper`.
    n_polish : int
        0: the batch is made of NSGA-II's points as they are. Otherwise the first point is
        the least predicted objective polished by SLSQP (:func:`local_minimize`, from the two
        front points of least predicted objective and the first point of
        `initial_population`: the best sample), which reaches bounds and constraint
        boundaries exactly; and, for a batch of two or more, the second is the largest
        ``log EI`` (plus ``log PoF``) polished from the `n_polish` population members of
        largest EI (a multistart as in egobox). A polished point that comes within
        `min_distance` of a sample is dropped (the GA's points take its place).
    predict_derivatives : callable, optional
        ``predict_derivatives(x) -> (f_mean, f_std, c_mean, c_std, df_mean, df_std, dc_mean,
        dc_std)``: `predict`'s values and their derivatives by ``x``, shapes as `predict`'s
        plus (n, n_var) and (n, n_con, n_var). Given, the polish uses these exact
        derivatives of its criteria (in either constraint mode) instead of forward
        differences.
    first_point : {"mean", "ei"}
        The first point of the batch (the point of a batch of one): the least predicted
        objective (of the front, or polished), or the largest ``log EI`` (plus ``log PoF``;
        the front's, or polished from the `n_polish` members of largest EI, as egobox
        chooses its points). With a polish and a batch of two or more, the other criterion
        gives the second point.
    polish_margin : float
        Standard deviations of a predicted constraint (``"mean"`` mode) that a polished
        point keeps inside the constraint's interval: a point polished onto the predicted
        boundary is as often infeasible as not, one kept a standard deviation inside is
        feasible with a probability of about 84 %, and the margin vanishes as the samples
        close in.

    Returns
    -------
    InfillResult
        The batch and the front of the search.

    Examples
    --------
    >>> def predict(x):  # a stand-in for kriging: mean |x - 0.3|^2, spread 0.1, no constraint
    ...     n, none = x.shape[0], np.zeros((x.shape[0], 0))
    ...     return np.sum((x - 0.3) ** 2, axis=1), np.full(n, 0.1), none, none
    >>> samples = np.array([[0.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    >>> res = infill_search(predict, [0.0, 0.0], [1.0, 1.0], 0.05, samples, 2, pop_size=8,
    ...                     n_generations=4, seed=0)
    >>> res.x.shape, bool(res.max_ei > 0.0)
    ((2, 2), True)
    """
    if believer_rule not in ("ei", "mean"):
        raise ValueError(f"`believer_rule` must be 'ei' or 'mean', got {plain(believer_rule)}.")
    lower, span, taken_u, settings = search_settings(
        lower, upper, constraint_mode, batch_size, x_samples, x_failed, con_lower, con_upper,
        pof_min, failure_radius)
    upper = np.asarray(upper, dtype=float)
    objectives = _objectives(predict, f_min, *settings)
    box = _search_box(search_box, lower, upper)
    rng = np.random.default_rng(seed)
    res = nsga2(objectives, *box, pop_size=pop_size, n_generations=n_generations,
                seed=rng, initial_population=initial_population)
    cand_u = (res.x - lower) / span
    front = np.flatnonzero(res.front_mask)
    if front.size == 0:  # nothing feasible: the least violating first front
        front = np.flatnonzero(res.rank == 0)
    order = front[np.argsort(res.f[front, 0], kind="stable")]
    polished, best_lei = polish_infill(
        _objectives(predict, f_min, *settings, margin=polish_margin), res, order,
        initial_population, n_polish, lower, upper, taken_u, min_distance, batch_size, box,
        _criterion_derivatives(predict_derivatives, f_min, *settings, margin=polish_margin),
        first_point)
    first = order if first_point == "mean" else front[np.argsort(res.f[front, 1],
                                                                 kind="stable")]
    k_front = max((1 if believe is not None else batch_size) - len(polished), 0)
    taken_p = np.vstack([taken_u, (polished.reshape(-1, lower.size) - lower) / span])
    picked = pick_candidates(first, cand_u, taken_p, k_front, min_distance)
    if len(picked) < k_front:  # fill from the rest of the population, best rank first
        already = np.vstack([taken_p, cand_u[picked]]) if picked else taken_p
        others = np.setdiff1d(np.arange(res.x.shape[0]), picked)
        others = others[np.lexsort((res.f[others, 0], res.rank[others]))]
        picked += pick_candidates(others, cand_u, already, k_front - len(picked), min_distance,
                                  spread=False)
    x_new = np.vstack([polished.reshape(-1, lower.size), res.x[picked]])
    if believe is not None and x_new.shape[0]:
        x_new = _believer_batch(x_new, res.x, predict, believe, settings, batch_size, taken_u,
                                min_distance, pop_size, max(n_generations // 2, 1), rng,
                                believer_std_ratio, f_min, believer_rule, batch_floor, box)
    # a collapsed population: the best EI among random points
    x_new = random_fill(objectives, 1, x_new, box, taken_u, lower, span, batch_size,
                        20 * pop_size, min_distance, np.random.default_rng(seed))
    feasible = np.flatnonzero(res.feasible)
    max_ei = float(np.exp(-res.f[feasible, 1].min())) if feasible.size else 0.0
    max_ei = max(max_ei, float(np.exp(best_lei)))
    return InfillResult(
        x=x_new,
        front_x=res.x[order], front_mean=res.f[order, 0], front_ei=np.exp(-res.f[order, 1]),
        max_ei=max_ei,
    )


def _believer_batch(x_new, population, predict, believe, settings, batch_size, taken_u,
                    min_distance, pop_size, n_generations, rng, std_ratio, f_min, rule,
                    floor, box):
    """Add the points the batch does not already explain, one at a time.

    The batch so far is taken as observed at its predicted means (``believe``: the means
    stay, the standard deviations near the batch fall). ``rule="ei"``: the next point has
    the largest believed log EI (plus log PoF); ``rule="mean"``: the least predicted
    objective among the points whose believed standard deviation keeps at least `std_ratio`
    of its value. Either keeps `floor` (unit cube) from every batch point.
    """

    def believed(xb):
        ub, predict_b = (xb - settings[4]) / settings[5], believe(xb)

        def criterion(x):
            near = floor - nearest_distance((x - settings[4]) / settings[5], ub)
            if rule == "mean":
                fm, fs, cm, cs = predict(x)
                g, _ = infill_constraints(x, cm, cs, *settings)
                g = np.c_[g, std_ratio * fs - predict_b(x)[1]]
                return fm[:, None], (np.c_[g, near] if floor > 0.0 else g)
            fm, fs, cm, cs = predict_b(x)
            g, log_pof = infill_constraints(x, cm, cs, *settings)
            lei = log_expected_improvement(fm, fs, f_min) + log_pof
            return -np.maximum(lei, _LOG_FLOOR)[:, None], np.c_[g, near]

        return criterion

    return grow_batch(list(x_new), believed, box, population, taken_u, settings[4],
                      settings[5], min_distance, batch_size, pop_size, n_generations, rng,
                      feasible_only=True)


def _search_box(search_box, lower, upper):
    """Return the (lower, upper) corners searched: `search_box` checked, or the bounds."""
    if search_box is None:
        return lower, upper
    lo, hi = (np.asarray(b, dtype=float).reshape(-1) for b in search_box)
    if lo.shape != lower.shape or hi.shape != lower.shape or np.any(lo < lower) \
            or np.any(hi > upper) or np.any(hi <= lo):
        raise ValueError(f"`search_box` must be two arrays of {lower.size} values with "
                         f"lower <= lo < hi <= upper, got {plain(search_box)}.")
    return lo, hi
