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
