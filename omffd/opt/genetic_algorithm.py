"""NSGA-II, the elitist non-dominated sorting genetic algorithm of Deb et al. (2002).

A small vectorized implementation: fast non-dominated sorting with constraint domination,
crowding distance, binary tournament, simulated binary crossover (SBX) and polynomial
mutation, both bounded (:mod:`omffd.opt.dominance`, :mod:`omffd.opt.variation`). It is used on
its own and as the inner optimizer of the infill searches of
:class:`omffd.opt.surrogate_driver.SurrogateDriver` (the multi-objective genetic algorithm of
Sec. V.A and Fig. 18 of the seed paper).

All objectives are minimized and a constraint ``g`` is satisfied when ``g <= 0``.
"""

import numpy as np

from omffd._messages import plain
from omffd.opt.dominance import constraint_violation, crowding_distance, fast_non_dominated_sort
from omffd.opt.nsga2_result import NSGA2Result
from omffd.opt.variation import polynomial_mutation, sbx_crossover

__all__ = ["nsga2"]


def _evaluate(func, x, n_con):
    out = func(x)
    if isinstance(out, tuple):
        f, g = out
    else:
        f, g = out, np.zeros((x.shape[0], 0))
    f = np.asarray(f, dtype=float).reshape(x.shape[0], -1)
    g = np.asarray(g, dtype=float).reshape(x.shape[0], -1)
    if n_con is not None and g.shape[1] != n_con:
        raise ValueError(f"`func` returned {g.shape[1]} constraints, expected {n_con}.")
    return f, g


def _tournament_pairs(n, rng):
    """Return (n, 2) competitor indices; every member competes twice (two permutations)."""
    return np.concatenate([rng.permutation(n), rng.permutation(n)]).reshape(n, 2)


def _pair_domination(fa, fb, cva, cvb):
    """Return +1 where `a` constraint-dominates `b`, -1 for the reverse, 0 otherwise."""
    a_le = np.all(fa <= fb, axis=1) & np.any(fa < fb, axis=1)
    b_le = np.all(fb <= fa, axis=1) & np.any(fb < fa, axis=1)
    feas = (cva == 0) & (cvb == 0)
    pareto = a_le.astype(int) - b_le.astype(int)
    by_cv = np.sign(cvb - cva).astype(int)
    return np.where(feas, pareto, by_cv)


def _survive(x, f, cv, n):
    """Return the indices of the `n` survivors by rank, then crowding distance.

    Copies of a point already in the population rank after every distinct point, which keeps
    the population from filling with copies of one extreme point (e.g. on ZDT2).
    """
    rank = fast_non_dominated_sort(f, cv)
    _, first = np.unique(x, axis=0, return_index=True)
    dup = np.ones(len(rank), dtype=bool)
    dup[first] = False
    rank = np.where(dup, rank.max() + 1, rank)
    crowd = crowding_distance(f, groups=rank)  # within each front
    order = np.lexsort((-crowd, rank))
    keep = order[:n]
    return keep, rank[keep], crowd[keep]


def nsga2(func, lower, upper, pop_size=100, n_generations=200, seed=None,
          initial_population=None, eta_c=15.0, eta_m=20.0, crossover_prob=0.9,
          mutation_prob=None):
    """Minimize several objectives with NSGA-II.

    Parameters
    ----------
    func : callable
        ``func(x)`` with ``x`` of shape (n, n_var) returns the objectives (n, n_obj), or a
        tuple ``(f, g)`` with constraints ``g`` of shape (n, n_con), satisfied where ``g <= 0``.
        It is called once per generation on the whole offspring population.
    lower, upper : (n_var,) array_like
        Bounds of the design variables.
    pop_size : int
        Population size (rounded up to an even number).
    n_generations : int
        Number of generations after the initial population.
    seed : int or numpy.random.Generator, optional
        Seed of the random generator.
    initial_population : (k, n_var) array_like, optional
        Points to put into the initial population; the rest is drawn uniformly.
    eta_c, eta_m : float
        Distribution indices of SBX crossover and polynomial mutation.
    crossover_prob : float
        Probability that a pair of parents is crossed.
    mutation_prob : float, optional
        Per-variable mutation probability; default ``1 / n_var``.

    Returns
    -------
    NSGA2Result
        The final population with its ranks; ``result.front_x`` is the feasible first front.

    Examples
    --------
    >>> res = nsga2(lambda x: np.c_[x[:, 0], 1 - x[:, 0]], [0.0], [1.0], pop_size=20,
    ...             n_generations=5, seed=0)
    >>> res.x.shape
    (20, 1)
    """
    lower = np.atleast_1d(np.asarray(lower, dtype=float))
    upper = np.atleast_1d(np.asarray(upper, dtype=float))
    if lower.ndim != 1 or lower.shape != upper.shape:
        raise ValueError("`lower` and `upper` must be 1-D arrays of the same length.")
    if np.any(upper < lower):
        raise ValueError("`upper` must be greater than or equal to `lower`.")
    if not isinstance(pop_size, (int, np.integer)) or pop_size < 2:
        raise ValueError(f"`pop_size` must be an integer >= 2, got {plain(pop_size)}.")
    if not isinstance(n_generations, (int, np.integer)) or n_generations < 0:
        raise ValueError(f"`n_generations` must be an integer >= 0, got {plain(n_generations)}.")
    rng = np.random.default_rng(seed)
    d = lower.size
    n = int(pop_size) + int(pop_size) % 2
    x = lower + rng.random((n, d)) * (upper - lower)
    if initial_population is not None:
        x0 = np.asarray(initial_population, dtype=float).reshape(-1, d)[:n]
        x[: len(x0)] = np.clip(x0, lower, upper)
    f, g = _evaluate(func, x, None)
    n_con = g.shape[1]
    cv = constraint_violation(g)
    keep, rank, crowd = _survive(x, f, cv, n)
    x, f, g, cv = x[keep], f[keep], g[keep], cv[keep]
    n_eval = n
    for _ in range(n_generations):
        # binary tournament: constraint domination, then crowding distance
        a = _tournament_pairs(n, rng)
        i, j = a[:, 0], a[:, 1]
        dom = _pair_domination(f[i], f[j], cv[i], cv[j])
        pick = np.where(dom > 0, i, np.where(dom < 0, j, -1))
        undecided = pick < 0
        by_crowd = np.where(crowd[i] > crowd[j], i, np.where(crowd[j] > crowd[i], j, -1))
        pick = np.where(undecided, by_crowd, pick)
        coin = np.where(rng.random(n) < 0.5, i, j)
        pick = np.where(pick < 0, coin, pick)
        c1, c2 = sbx_crossover(x[pick[0::2]], x[pick[1::2]], lower, upper, rng,
                               eta=eta_c, prob=crossover_prob)
        xo = polynomial_mutation(np.vstack([c1, c2]), lower, upper, rng, eta=eta_m,
                                 prob=mutation_prob)
        fo, go = _evaluate(func, xo, n_con)
        n_eval += n
        xa, fa, ga = np.vstack([x, xo]), np.vstack([f, fo]), np.vstack([g, go])
        cva = constraint_violation(ga)
        keep, rank, crowd = _survive(xa, fa, cva, n)
        x, f, g, cv = xa[keep], fa[keep], ga[keep], cva[keep]
    return NSGA2Result(x=x, f=f, g=g, rank=fast_non_dominated_sort(f, cv),
                       n_evaluations=n_eval, n_generations=int(n_generations))
