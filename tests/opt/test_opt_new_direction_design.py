import pickle

import numpy as np
import openmdao.api as om
import pytest

from omffd.opt.analytic_comp import AnalyticComp
from omffd.opt.hierarchical import HierarchicalOptimization
from omffd.opt.new_direction_design import new_direction_design
from omffd.opt.surrogate_driver import SurrogateDriver

T = np.linspace(0.0, 1.0, 101)
COARSE, FINE = np.array([0.0, 0.5, 1.0]), np.linspace(0.0, 1.0, 5)
FAST = dict(infill_pop_size=40, infill_generations=30, sobol_samples=0, seed=0, progress=False)


def _misfit(knots):
    """Mean squared distance of the piecewise-linear curve through (knots, y) to sin(2 pi t)."""
    def f(y):
        curves = np.array([np.interp(T, knots, yi) for yi in np.atleast_2d(y)])
        return np.mean((curves - np.sin(2 * np.pi * T)) ** 2, axis=1)

    return f


def _builder(knots, **options):
    def build():
        prob = om.Problem(reports=False)
        prob.model.add_subsystem("a", AnalyticComp(func=_misfit(knots), n_var=len(knots)),
                                 promotes=["*"])
        prob.model.add_design_var("x", lower=-1.5, upper=1.5, ref=3.0)
        prob.model.add_objective("f")
        prob.driver = SurrogateDriver(**{**FAST, **options})
        return prob

    return build


def _mapping(x):
    return np.array([np.interp(FINE, COARSE, xi) for xi in x])


def test_design_moves_the_interpolated_variables_only_on_both_sides_within_the_bounds():
    rng = np.random.default_rng(1)
    coarse = rng.uniform(-1.0, 1.0, (20, 3))
    x = _mapping(coarse)  # knots 0.25 and 0.75 interpolated: two new directions
    lower, upper = np.full(5, -1.5), np.full(5, 1.5)
    center = x[3]
    pts = new_direction_design(x, center, lower, upper, 0.1)
    assert pts.shape == (4, 5)
    moved = [int(np.flatnonzero(p != center)[0]) for p in pts]
    assert sorted(moved) == [1, 1, 3, 3]
    assert np.all(np.sum(pts != center, axis=1) == 1)
    np.testing.assert_allclose(np.abs(pts - center).sum(axis=1), 0.3, rtol=1e-12)
    # one side: towards the farther bound
    one = new_direction_design(x, center, lower, upper, 0.1, sides=1)
    assert one.shape == (2, 5)
    for p in one:
        j = int(np.flatnonzero(p != center)[0])
        away = np.sign(p[j] - center[j])
        assert away == (1.0 if upper[j] - center[j] >= center[j] - lower[j] else -1.0)


def test_design_clips_to_the_bounds_and_drops_points_clipped_onto_the_center():
    x = _mapping(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0], [1.0, 1.0, 0.0]]))
    lower, upper = np.full(5, -1.0), np.full(5, 1.0)
    center = np.array([0.0, 1.0, 0.0, 0.95, 0.0])  # knot 0.25 on its upper bound, 0.75 near it
    pts = new_direction_design(x, center, lower, upper, 0.25)
    assert np.all((pts >= lower) & (pts <= upper))
    values = sorted((int(np.flatnonzero(p != center)[0]), float(p[p != center][0])) for p in pts)
    assert [j for j, _ in values] == [1, 3, 3]
    np.testing.assert_allclose([v for _, v in values], [0.5, 0.45, 1.0], rtol=1e-12)


def test_n_new_takes_the_directions_of_the_smallest_singular_values_of_curved_samples():
    coarse = np.random.default_rng(2).uniform(-1.0, 1.0, (30, 3))
    x = _mapping(coarse)
    x[:, 1] += 0.01 * coarse[:, 0] ** 2  # a slightly curved map: the samples have full rank
    x[:, 3] += 0.01 * coarse[:, 2] ** 2
    lower, upper = np.full(5, -1.5), np.full(5, 1.5)
    assert new_direction_design(x, x[0], lower, upper, 0.1).shape == (0, 5)
    pts = new_direction_design(x, x[0], lower, upper, 0.1, n_new=2)
    assert sorted(int(np.flatnonzero(p != x[0])[0]) for p in pts) == [1, 1, 3, 3]


def test_design_is_empty_when_the_samples_span_every_direction():
    x = np.random.default_rng(0).random((10, 3))
    assert new_direction_design(x, x[0], np.zeros(3), np.ones(3), 0.2).shape == (0, 3)


@pytest.mark.parametrize("kwargs, match", [
    (dict(step=0.0), "`step` must be a number in \\(0, 1\\]"),
    (dict(step=1.5), "`step` must be a number in \\(0, 1\\]"),
    (dict(step="0.1"), "`step` must be a number"),
    (dict(sides=3), "`sides` must be 1 or 2, got 3"),
    (dict(n_new=6), "`n_new` must be an integer in \\[0, 5\\], got 6"),
    (dict(n_new=1.0), "`n_new` must be an integer"),
    (dict(center=np.zeros(4)), "`center` must have shape \\(5,\\)"),
    (dict(upper=-np.ones(5)), "`lower` and `upper` must have shape \\(5,\\) with lower < upper"),
])
def test_design_rejects_bad_arguments(kwargs, match):
    x = _mapping(np.random.default_rng(0).random((6, 3)))
    args = dict(x=x, center=x[0], lower=np.zeros(5), upper=np.ones(5), step=0.1)
    with pytest.raises(ValueError, match=match):
        new_direction_design(**{**args, **kwargs})


def _run(step, n_fine, given=()):
    hier = HierarchicalOptimization([
        _builder(COARSE, n_initial=12, max_evaluations=24, batch_size=4),
        (_builder(FINE, max_evaluations=n_fine, batch_size=4), _mapping),
    ], new_direction_step=step)
    return hier.run(given)


@pytest.fixture(scope="module")
def two_levels():
    """A run with the axial design: 24 coarse, then 8 fine evaluations (4 of them axial)."""
    return _run(0.1, 8)


def test_fine_level_starts_with_the_axial_design_counted_in_its_budget(two_levels):
    res = two_levels
    c, f = res.levels
    ev = np.flatnonzero(f.source == "evaluated")
    assert ev.size == 8 == f.n_evaluations
    best = _mapping(c.x_model[c.best_index][None])[0]
    first = f.x_model[ev[:4]]
    # the first four evaluations: knots 0.25 and 0.75 moved by -+0.3 (a tenth of the range)
    expected = np.repeat(best[None], 4, axis=0)
    for row, (j, d) in enumerate([(1, -0.3), (1, 0.3), (3, -0.3), (3, 0.3)]):
        expected[row, j] += d
    assert sorted(map(tuple, np.round(first, 12))) == sorted(map(tuple, np.round(expected, 12)))
    assert f.cycle[ev[:4]].tolist() == [0] * 4
    # moving a new knot towards the sine lowers the misfit below the coarse optimum at once:
    # the axial points alone give the fine level's best at least this much below the coarse's
    assert f.f[ev[:4]].min() < c.best_f - 0.02


def test_the_axial_design_lets_the_fine_level_fit_the_added_knots():
    """3 then 7 knots (4 new directions), 16 fine evaluations of which 8 axial points.

    On each of three seeds the fine level ends lower with the design than without it
    (measured on 25 December 2026: 0.0102, 0.0048, 0.0040 against 0.0509, 0.0109, 0.0064),
    and below 0.02 with it: 8 of the 16 evaluations on the new knots are worth more than 16
    infill points whose kriging knows nothing along them.
    """
    fine = np.linspace(0.0, 1.0, 7)

    def mapping(x):
        return np.array([np.interp(fine, COARSE, xi) for xi in x])

    def run(step, seed):
        return HierarchicalOptimization([
            _builder(COARSE, n_initial=12, max_evaluations=24, batch_size=4, seed=seed),
            (_builder(fine, max_evaluations=16, batch_size=4, seed=seed), mapping),
        ], new_direction_step=step).run()

    for seed in (0, 1, 2):
        with_design, without = run(0.1, seed), run(None, seed)
        assert with_design.levels[0].best_f == without.levels[0].best_f > 0.2
        assert with_design.levels[1].n_evaluations == 16 == without.levels[1].n_evaluations
        assert with_design.levels[1].best_f < min(0.02, without.levels[1].best_f)


def test_given_results_are_not_run_again(tmp_path, two_levels):
    full = two_levels
    path = tmp_path / "coarse.pkl"
    path.write_bytes(pickle.dumps(full.levels[0]))
    def coarse_not_run():
        raise AssertionError("the given coarse level was built again")

    again = HierarchicalOptimization([
        coarse_not_run, (_builder(FINE, max_evaluations=8, batch_size=4), _mapping),
    ], new_direction_step=0.1).run(given=(pickle.loads(path.read_bytes()),))
    assert again.n_evaluations == full.n_evaluations  # the coarse level's counted once
    np.testing.assert_array_equal(again.levels[1].x, full.levels[1].x)
    np.testing.assert_array_equal(again.levels[1].f, full.levels[1].f)
    with pytest.raises(ValueError, match="`given` holds 3 results for 2 levels"):
        _run(0.1, 8, given=(full.levels[0],) * 3)
    with pytest.raises(TypeError, match=r"`given\[0\]` must be a SurrogateResult, got dict"):
        _run(0.1, 8, given=({"x": 1},))


@pytest.mark.parametrize("kwargs, match", [
    (dict(new_direction_step=0.0), "`new_direction_step` must be a number in \\(0, 1\\]"),
    (dict(new_direction_step="a"), "`new_direction_step` must be a number"),
    (dict(new_direction_step=True), "`new_direction_step` must be a number in"),
    (dict(new_direction_sides=0), "`new_direction_sides` must be 1 or 2, got 0"),
])
def test_hierarchical_rejects_bad_new_direction_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        HierarchicalOptimization([_builder(COARSE)], **kwargs)


def test_new_direction_design_refuses_a_finer_driver_with_its_own_initial_cases():
    hier = HierarchicalOptimization([
        _builder(COARSE, n_initial=8, max_evaluations=8),
        (_builder(FINE, max_evaluations=4, initial_cases=[{"x": np.zeros(5)}]), _mapping),
    ], new_direction_step=0.1)
    with pytest.raises(ValueError, match="must not have their own"):
        hier.run()


def test_a_restarted_fine_level_replays_the_axial_design_without_running_the_model(tmp_path,
                                                                                   two_levels):
    def fine_builder(path, **options):
        build = _builder(FINE, max_evaluations=8, batch_size=4, **options)

        def with_recorder():
            prob = build()
            prob.driver.add_recorder(om.SqliteRecorder(str(path)))
            return prob

        return with_recorder

    coarse = two_levels.levels[0]

    def run(build):
        return HierarchicalOptimization([_builder(COARSE), (build, _mapping)],
                                        new_direction_step=0.1).run(given=[coarse])

    a = run(fine_builder(tmp_path / "a.sql")).levels[1]
    b = run(fine_builder(tmp_path / "b.sql", restart_from=str(tmp_path / "a.sql"))).levels[1]
    np.testing.assert_array_equal(b.x, a.x)
    np.testing.assert_array_equal(b.f, a.f)
    assert np.sum(a.source == "evaluated") == 8 and np.sum(b.source == "evaluated") == 0
    assert np.sum(b.source == "restart") == 8


def _infeasible_builder(knots, **options):
    """The misfit of `knots` under a constraint no design meets (x[0] <= -2 in [-1.5, 1.5])."""
    def build():
        prob = _builder(knots, **options)()
        prob.model.add_subsystem("g", om.ExecComp("g = x[0]", x=np.zeros(len(knots))),
                                 promotes=["*"])
        prob.model.add_constraint("g", upper=-2.0)
        return prob

    return build


def test_without_a_feasible_coarse_sample_the_fine_level_starts_without_the_design():
    hier = HierarchicalOptimization([
        _infeasible_builder(COARSE, n_initial=6, max_evaluations=6),
        (_infeasible_builder(FINE, max_evaluations=4, batch_size=4), _mapping),
    ], new_direction_step=0.1)
    with pytest.warns(UserWarning, match="no feasible sample to centre the axial design on"):
        res = hier.run()
    assert res.levels[0].best_index is None
    fine = res.levels[1]
    assert np.sum(fine.source == "evaluated") == 4
    assert not np.any(fine.cycle[fine.source == "evaluated"] == 0)  # no axial cycle-0 points
