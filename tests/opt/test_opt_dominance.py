import numpy as np
import pytest

from omffd.opt.dominance import non_dominated


@pytest.mark.parametrize("seed", range(5))
def test_non_dominated_matches_a_brute_force_definition_with_ties_and_nan(seed):
    rng = np.random.default_rng(seed)
    f = rng.integers(0, 5, size=(40, 3)).astype(float)  # many ties and copies
    f[rng.random(40) < 0.1, 1] = np.nan
    keep = non_dominated(f)
    for i in range(len(f)):
        if np.any(np.isnan(f[i])):
            assert not keep[i]
            continue
        others = [j for j in range(len(f)) if j != i and not np.any(np.isnan(f[j]))]
        dominated = any(np.all(f[j] <= f[i]) and np.any(f[j] < f[i]) for j in others)
        copy_before = any(np.all(f[j] == f[i]) for j in others if j < i)
        assert keep[i] == (not dominated and not copy_before)


def test_non_dominated_rejects_a_flat_array():
    with pytest.raises(ValueError, match="`f` must be a 2-dimensional array"):
        non_dominated([1.0, 2.0])


def test_pareto_indices_are_sorted_by_the_first_objective_within_the_mask():
    from omffd.opt.dominance import pareto_indices

    f = np.array([[3.0, 0.0], [0.0, 3.0], [1.0, 1.0], [2.0, 2.0], [0.5, 0.5]])
    assert pareto_indices(f).tolist() == [1, 4, 0]
    assert pareto_indices(f, [True, True, True, True, False]).tolist() == [1, 2, 0]
    assert pareto_indices(f, np.zeros(5, bool)).tolist() == []
    with pytest.raises(ValueError, match="`f` must be a 2-dimensional array"):
        pareto_indices([1.0])


def test_compromise_is_the_design_nearest_the_ideal_point_in_scaled_objectives():
    from omffd.opt.dominance import compromise_index

    # unit independence: scaling an objective does not change the compromise
    f = np.array([[0.0, 1.0], [0.3, 0.45], [0.6, 0.2], [1.0, 0.0]])
    assert compromise_index(f) == compromise_index(f * [1000.0, 0.01]) == 1
    assert compromise_index([[2.0, 5.0]]) == 0
    with pytest.raises(ValueError, match=r"`f` must have shape \(p, n_obj\) with p >= 1"):
        compromise_index(np.zeros((0, 2)))
