import numpy as np
import pytest

from omffd.opt.analytic_problems import zdt1
from omffd.opt.dominance import non_dominated
from omffd.opt.pareto_infill import pareto_infill_search
from omffd.opt.surrogate import KrigingSurrogate

LO, HI = np.zeros(3), np.ones(3)


def _models(seed=0, n=15):
    rng = np.random.default_rng(seed)
    x = rng.random((n, 3))
    sur = KrigingSurrogate(LO, HI, seed=0).fit(x, zdt1(x))
    empty = np.zeros((0, 0))

    def predict(z):
        m, s = sur.predict(z)
        return m, s, empty.reshape(len(z), 0), empty.reshape(len(z), 0)

    def believe(xb):
        def predict_b(z):
            m, s = sur.condition(z, xb)
            return m, s, empty.reshape(len(z), 0), empty.reshape(len(z), 0)

        return predict_b

    return x, zdt1(x), predict, believe


@pytest.mark.parametrize("with_believer", [True, False])
def test_batch_is_distinct_away_from_the_samples_and_the_predicted_front_non_dominated(
        with_believer):
    x, f, predict, believe = _models()
    res = pareto_infill_search(predict, LO, HI, f[non_dominated(f)], [1.1, 10.0], x, 4,
                               pop_size=40, n_generations=20, seed=1,
                               believe=believe if with_believer else None)
    assert res.x.shape == (4, 3)
    pts = np.vstack([x, res.x])
    d = np.linalg.norm(pts[:, None] - pts[None], axis=2) + np.eye(len(pts))
    assert d[len(x):].min() > 1e-3
    assert res.front_mean.shape == (res.front_x.shape[0], 2) and res.front_x.shape[0] > 0
    assert np.all(non_dominated(res.front_mean))
    assert np.all(np.diff(res.front_mean[:, 0]) >= 0)
    assert res.max_ei > 0 and np.all(res.front_ei >= 0)


def test_believer_spreads_the_batch_where_the_first_pick_leaves_improvement():
    x, f, predict, believe = _models(seed=2)
    res = pareto_infill_search(predict, LO, HI, f[non_dominated(f)], [1.1, 10.0], x, 3,
                               pop_size=40, n_generations=20, seed=0, believe=believe)
    # each later point improves the believed front more than a copy of the first point would
    d = np.linalg.norm(res.x[1:] - res.x[0], axis=1)
    assert np.all(d > 0.05)


def test_pareto_infill_rejects_bad_arguments():
    x, f, predict, _ = _models()
    with pytest.raises(ValueError, match="`batch_size` must be an integer >= 1, got 0"):
        pareto_infill_search(predict, LO, HI, f, [1.1, 10.0], x, 0)
    with pytest.raises(ValueError, match="`constraint_mode` must be 'mean' or 'pof'"):
        pareto_infill_search(predict, LO, HI, f, [1.1, 10.0], x, 2, constraint_mode="bad")
