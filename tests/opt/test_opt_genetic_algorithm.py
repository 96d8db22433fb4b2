import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from omffd.opt.analytic_problems import bnh, zdt1, zdt2, zdt3
from omffd.opt.dominance import constraint_violation, crowding_distance, fast_non_dominated_sort
from omffd.opt.genetic_algorithm import nsga2
from omffd.opt.hypervolume_indicator import hypervolume_2d
from omffd.opt.variation import polynomial_mutation, sbx_crossover

PROBLEMS = {
    "zdt1": (zdt1, np.zeros(30), np.ones(30), [1.1, 1.1], 0),
    "zdt2": (zdt2, np.zeros(30), np.ones(30), [1.1, 1.1], 0),
    "zdt3": (zdt3, np.zeros(30), np.ones(30), [1.1, 1.1], 0),
    "bnh": (bnh, np.zeros(2), np.array([5.0, 3.0]), [140.0, 50.0], 2),
}


def _brute_force_ranks(f, cv):
    n = len(f)
    dom = np.zeros((n, n), dtype=bool)
    for i in range(n):
        for j in range(n):
            if cv[i] == 0 and cv[j] == 0:
                dom[i, j] = np.all(f[i] <= f[j]) and np.any(f[i] < f[j])
            else:
                dom[i, j] = cv[i] < cv[j]
    rank = np.full(n, -1)
    left = set(range(n))
    level = 0
    while left:
        front = {j for j in left if not any(dom[i, j] for i in left)}
        for j in front:
            rank[j] = level
        left -= front
        level += 1
    return rank


def _textbook_crowding(f):
    """Deb's crowding distance of one front, one objective at a time (stable sorts)."""
    n = len(f)
    dist = np.zeros(n)
    if n <= 2:
        return np.full(n, np.inf)
    for k in range(f.shape[1]):
        order = np.argsort(f[:, k], kind="stable")
        fk = f[order, k]
        with np.errstate(invalid="ignore"):
            span = fk[-1] - fk[0]
        for a in range(1, n - 1):
            if span > 0 and np.isfinite(span):
                dist[order[a]] += (fk[a + 1] - fk[a - 1]) / span
        dist[order[0]] = dist[order[-1]] = np.inf
    return dist


@settings(max_examples=60, deadline=None)
@given(arrays(float, st.tuples(st.integers(1, 25), st.integers(1, 3)),
              elements=st.integers(0, 5).map(float)),
       st.data())
def test_fast_non_dominated_sort_matches_brute_force_definition(f, data):
    cv = np.array(data.draw(st.lists(st.sampled_from([0.0, 0.0, 1.0, 2.5, np.inf]),
                                     min_size=len(f), max_size=len(f))))
    f = np.where(np.asarray(data.draw(arrays(bool, f.shape))), np.inf, f)
    np.testing.assert_array_equal(fast_non_dominated_sort(f, cv), _brute_force_ranks(f, cv))


@settings(max_examples=60, deadline=None)
@given(arrays(float, st.tuples(st.integers(1, 30), st.integers(1, 3)),
              elements=st.integers(0, 4).map(float)),
       st.data())
def test_crowding_distance_by_groups_matches_the_textbook_loop_on_each_group(f, data):
    groups = np.array(data.draw(st.lists(st.integers(0, 4), min_size=len(f),
                                         max_size=len(f))))
    f = np.where(np.asarray(data.draw(arrays(bool, f.shape))), np.inf, f)
    both = crowding_distance(f, groups=groups)
    for g in np.unique(groups):
        np.testing.assert_array_equal(both[groups == g], _textbook_crowding(f[groups == g]))


def test_feasible_point_dominates_infeasible_point_with_better_objectives():
    f = np.array([[1.0, 1.0], [0.0, 0.0]])
    rank = fast_non_dominated_sort(f, cv=np.array([0.0, 0.5]))
    assert rank.tolist() == [0, 1]


def test_crowding_distance_gives_inf_to_extremes_and_equal_values_to_uniform_interior():
    t = np.linspace(0, 1, 6)
    d = crowding_distance(np.c_[t, 1 - t])
    assert np.isinf(d[0]) and np.isinf(d[-1])
    np.testing.assert_allclose(d[1:-1], 2 * 2 * 0.2)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000))
def test_variation_operators_keep_children_within_bounds(seed):
    rng = np.random.default_rng(seed)
    lo, hi = np.array([-1.0, 0.0, 5.0]), np.array([1.0, 1e-3, 50.0])
    p1 = lo + rng.random((20, 3)) * (hi - lo)
    p2 = lo + rng.random((20, 3)) * (hi - lo)
    c1, c2 = sbx_crossover(p1, p2, lo, hi, rng)
    m = polynomial_mutation(np.vstack([c1, c2]), lo, hi, rng, prob=1.0)
    for c in (c1, c2, m):
        assert np.all(c >= lo) and np.all(c <= hi)


def test_sbx_children_average_to_parents_midpoint_for_interior_parents():
    rng = np.random.default_rng(0)
    p1 = np.full((20000, 1), 0.4)
    p2 = np.full((20000, 1), 0.6)
    c1, c2 = sbx_crossover(p1, p2, np.array([0.0]), np.array([1.0]), rng, prob=1.0, prob_var=1.0)
    np.testing.assert_allclose(np.mean(c1 + c2) / 2, 0.5, atol=2e-3)
    assert np.std(c1) > 0.01


def test_constraint_violation_sums_positive_parts_and_treats_nan_as_infinite():
    v = constraint_violation(np.array([[-1.0, 2.0], [0.5, 0.5], [np.nan, 0.0]]))
    assert v[0] == 2.0 and v[1] == 1.0 and np.isinf(v[2])


def test_nsga2_is_reproducible_with_a_seed_and_differs_between_seeds():
    a = nsga2(zdt1, np.zeros(5), np.ones(5), pop_size=20, n_generations=5, seed=3)
    b = nsga2(zdt1, np.zeros(5), np.ones(5), pop_size=20, n_generations=5, seed=3)
    c = nsga2(zdt1, np.zeros(5), np.ones(5), pop_size=20, n_generations=5, seed=4)
    np.testing.assert_array_equal(a.x, b.x)
    assert not np.array_equal(a.x, c.x)
    assert a.n_evaluations == 20 * 6


def test_nsga2_front_of_bnh_is_feasible():
    res = nsga2(bnh, [0, 0], [5, 3], pop_size=40, n_generations=30, seed=0)
    _, g = bnh(res.front_x)
    assert res.front_x.shape[0] > 10
    assert np.all(g <= 0)


@pytest.mark.parametrize("kwargs, match", [
    (dict(lower=[0, 0], upper=[1]), "`lower` and `upper`"),
    (dict(lower=[1.0], upper=[0.0]), "`upper` must be greater"),
    (dict(lower=[0.0], upper=[1.0], pop_size=1), "`pop_size`"),
    (dict(lower=[0.0], upper=[1.0], n_generations=-1), "`n_generations`"),
])
def test_nsga2_rejects_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        nsga2(lambda x: x, **kwargs)


def _pymoo_hv(name, seed, n_gen):
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    fn, lo, hi, ref, n_con = PROBLEMS[name]

    class Wrapped(Problem):
        def __init__(self):
            super().__init__(n_var=len(lo), n_obj=2, n_ieq_constr=n_con, xl=lo, xu=hi)

        def _evaluate(self, x, out, *args, **kwargs):
            r = fn(x)
            if isinstance(r, tuple):
                out["F"], out["G"] = r
            else:
                out["F"] = r

    res = minimize(Wrapped(), NSGA2(pop_size=100), ("n_gen", n_gen), seed=seed, verbose=False)
    return hypervolume_2d(res.F if res.F is not None else np.zeros((0, 2)), ref)


def _omffd_hv(name, seed, n_gen):
    fn, lo, hi, ref, _ = PROBLEMS[name]
    # pymoo counts the initial population as generation 1: equal evaluations
    res = nsga2(fn, lo, hi, pop_size=100, n_generations=n_gen - 1, seed=seed)
    return hypervolume_2d(res.front_f, ref)


def _ratio(name, seeds, n_gen):
    ours = np.median([_omffd_hv(name, s, n_gen) for s in seeds])
    theirs = np.median([_pymoo_hv(name, s, n_gen) for s in seeds])
    return ours / theirs


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_nsga2_hypervolume_at_least_98_percent_of_pymoo_quick(name):
    pytest.importorskip("pymoo")
    assert _ratio(name, seeds=range(3), n_gen=100) >= 0.98


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_nsga2_hypervolume_at_least_98_percent_of_pymoo_pop100_gen200_5_seeds(name):
    pytest.importorskip("pymoo")
    assert _ratio(name, seeds=range(5), n_gen=200) >= 0.98
