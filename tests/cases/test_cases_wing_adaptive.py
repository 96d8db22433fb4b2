import numpy as np
import pytest

from omffd.cases.wing_adaptive import AdaptivePilots
from omffd.opt.sobol import SobolIndices

#: The coarse wing's stations: 20 % (fixed), the kink (40 %), the tip.
STATIONS = [0.2, 0.4, 1.0]
#: Layout of the coarse variables: kink LE x, LE z, TE x, TE z, tip LE x, ..., then alpha.
KINK = {"LE x": 0, "LE z": 1, "TE x": 2, "TE z": 3}
TIP = {k: v + 4 for k, v in KINK.items()}


def _sobol(total, first=None):
    total = np.asarray(total, dtype=float)
    first = 0.8 * total if first is None else np.asarray(first, dtype=float)
    return SobolIndices(first=first, total=total, variance=2.0,
                        names=tuple(f"x{i}" for i in range(total.size)))


def test_scores_interpolate_each_edge_and_direction_along_the_span_from_a_zero_root():
    total = np.zeros(9)
    total[KINK["LE x"]], total[TIP["LE x"]] = 0.4, 0.1     # only the leading-edge x matters
    total[8] = 0.5                                          # alpha: not a pilot, ignored
    choice = AdaptivePilots.choose(_sobol(total), STATIONS, n_select=3)
    le_x = choice.scores[:, 0, 0]
    # by hand: 30 % halfway from the fixed root (0) to the kink (0.4); 50 % a sixth of the
    # way from the kink (0.4) to the tip (0.1); 90 % five sixths of the way
    np.testing.assert_allclose(le_x, [0.2, 0.35, 0.3, 0.25, 0.2, 0.15], rtol=0, atol=1e-15)
    assert np.all(choice.scores[:, 0, 1] == 0) and np.all(choice.scores[:, 1] == 0)
    assert choice.chosen == ("LE 50% x", "LE 60% x", "LE 70% x")


def test_candidates_at_different_spans_differ_when_only_the_kink_matters():
    # attaching candidates to their nearest coarse station tied 30-70 %; interpolation does not
    total = np.zeros(9)
    total[KINK["TE z"]] = 0.9
    choice = AdaptivePilots.choose(_sobol(total), [0.2, 0.40135064, 1.0], n_select=2)
    te_z = choice.scores[:, 1, 1]                 # the DLR-F4's kink, at 40.1 %
    assert np.unique(te_z).size == te_z.size
    np.testing.assert_allclose(te_z[[0, 3]], 0.9 * np.array([0.1 / 0.20135064,
                                                            0.3 / 0.59864936]), rtol=1e-14)
    assert choice.chosen == ("TE 50% z", "TE 60% z")          # the two nearest the kink


def test_a_known_choice_from_a_hand_made_significance():
    # tip TE z dominates, then kink LE x; the other six pilot variables are small
    total = np.array([0.30, 0.01, 0.02, 0.03, 0.02, 0.01, 0.04, 0.50, 0.07])
    choice = AdaptivePilots.choose(_sobol(total), STATIONS, n_select=8)
    # TE z: 0.03 at the kink, 0.50 at the tip -> 90 % 0.4217, 80 % 0.3433, 70 % 0.2650,
    # 60 % 0.1867, 50 % 0.1083; LE x: 0.30 at the kink, 0.02 at the tip -> 50 % 0.2533,
    # 60 % 0.2067, 70 % 0.16, 30 % 0.15 (half the kink's), 80 % 0.1133
    assert choice.chosen == ("TE 90% z", "TE 80% z", "TE 70% z", "LE 50% x", "LE 60% x",
                             "TE 60% z", "LE 70% x", "LE 30% x")
    stations, free = choice.refine_arguments()
    assert stations.tolist() == [0.3, 0.5, 0.6, 0.7, 0.8, 0.9]
    assert free.sum() == 8 and free[:, 0, 0].tolist() == [True, True, True, True, False, False]
    assert free[:, 1, 1].tolist() == [False, False, True, True, True, True]
    assert choice.markdown().splitlines()[6] == "| TE 90% z | 0.4217 | yes |  |"
    assert choice.skipped == {} and choice.min_spacing == 0.0      # no spacing rule asked


def test_negative_estimates_count_as_zero_and_the_first_order_indices_do_not_score():
    total = np.full(9, 0.1)
    total[KINK["LE z"]] = -0.05                 # a sampling error of a small index
    first = np.zeros(9)
    first[TIP["TE x"]] = 0.9                    # first-order indices are not the score
    choice = AdaptivePilots.choose(_sobol(total, first), STATIONS, n_select=1)
    np.testing.assert_allclose(choice.scores[0, 0, 1], 0.0, atol=0)     # LE 30 % z
    np.testing.assert_allclose(choice.scores[-1, 0, 0], 0.1, atol=1e-15)
    assert choice.chosen == ("LE 50% x",)     # all 0.1 from 50 %: the first in the order


def test_choice_survives_the_manifest_and_refines_the_wing(levels):
    _, coarse, _, _ = levels
    total = np.array([0.30, 0.01, 0.02, 0.03, 0.02, 0.01, 0.04, 0.50, 0.07])
    choice = AdaptivePilots.choose(_sobol(total), coarse.stations)
    again = AdaptivePilots.from_dict(choice.as_dict())
    assert again.chosen == choice.chosen
    np.testing.assert_array_equal(again.scores, choice.scores)
    fine, _ = coarse.refine(*choice.refine_arguments())
    assert fine.n_dv == coarse.n_dv + 8
    assert sorted(fine.names[coarse.n_dv:]) == sorted(choice.chosen)


def test_spacing_rule_skips_the_pilots_the_unspaced_score_would_crowd_together():
    # the kink's leading-edge z dominates (as in the default runs' coarse levels): unspaced,
    # its interpolated score takes LE z at 50, 60, 70 and 30 %, four pilots within 0.3 of the
    # semispan beside the kink's
    total = np.array([0.02, 0.32, 0.16, 0.13, 0.01, 0.01, 0.01, 0.01, 0.45])
    unspaced = AdaptivePilots.choose(_sobol(total), STATIONS, n_select=4)
    assert unspaced.chosen == ("LE 50% z", "LE 60% z", "LE 70% z", "LE 30% z")
    spaced = AdaptivePilots.choose(_sobol(total), STATIONS, n_select=4, min_spacing=0.15)
    # 50 % is 0.1 from the kink, 70 % 0.1 from the chosen 60 %, 30 % 0.1 from the fixed
    # 20 %; by hand the scores after LE 60 % z (0.2167): TE 50 % x 0.135 (0.1 from the
    # kink's TE x: skipped), LE 80 % z 0.1133, TE 60 % x 0.11 (TE 50 % z as much: skipped),
    # TE 60 % z 0.09
    assert spaced.chosen == ("LE 60% z", "LE 80% z", "TE 60% x", "TE 60% z")
    assert spaced.skipped["LE 50% z"].startswith("0.100 of the semispan from LE 40% z "
                                                 "(coarse), closer than")
    assert spaced.skipped["LE 70% z"].startswith("0.100 of the semispan from LE 60% z (chosen)")
    assert spaced.skipped["LE 30% z"].startswith("0.100 of the semispan from LE 20% z (fixed)")
    assert spaced.skipped["TE 50% x"].startswith("0.100 of the semispan from TE 40% x")
    # the rule spaces one edge and direction only: LE 60 % x may sit beside LE 60 % z, and
    # a candidate 0.2 from every pilot of its kind is not skipped
    assert "LE 60% x" not in spaced.skipped and "LE 80% z" not in spaced.skipped
    table = spaced.markdown()
    assert "| LE 50% z | 0.2683 |  | 0.100 of the semispan from LE 40% z (coarse)" in table
    again = AdaptivePilots.from_dict(spaced.as_dict())
    assert again.skipped == spaced.skipped and again.min_spacing == 0.15


def test_spacing_rule_leaves_the_human_choice_on_the_dlr_f4_lattice(levels):
    # on the DLR-F4's lattice (layers 0.151 of the semispan apart) only 60, 70 and 80 % are
    # a layer from the coarse pilots, and 70 % is too close to either: whatever the
    # significance, the 8 variables are those of the pilots at 60 % and 80 %
    _, coarse, fine, _ = levels
    spacing = AdaptivePilots.layer_spacing(coarse)
    assert spacing == pytest.approx(1.06 / 7, rel=1e-12)        # 10 layers, cubic, 1.06 b/2
    for total in ([0.30, 0.01, 0.02, 0.03, 0.02, 0.01, 0.04, 0.50, 0.07],     # tip TE z
                  [0.02, 0.32, 0.16, 0.13, 0.01, 0.01, 0.01, 0.01, 0.45],     # kink LE z
                  np.full(9, 0.1)):                                          # all tied
        choice = AdaptivePilots.choose(_sobol(total), coarse.stations, min_spacing=spacing)
        stations, free = choice.refine_arguments()
        assert stations.tolist() == [0.6, 0.8] and free.all()
        assert len(choice.skipped) == 16
    chosen, _ = coarse.refine(*choice.refine_arguments())
    assert chosen.names == fine.names


def test_layer_spacing_is_read_from_the_lattice(levels):
    from types import SimpleNamespace

    wing = levels[0]
    finer = SimpleNamespace(geometry=wing, lattice=wing.lattice((7, 13, 4)))
    assert AdaptivePilots.layer_spacing(finer) == pytest.approx(1.06 / 10, rel=1e-12)


def test_errors_name_the_argument():
    sob = _sobol(np.full(9, 0.1))
    with pytest.raises(TypeError, match="sobol must be a SobolIndices .* got NoneType"):
        AdaptivePilots.choose(None, STATIONS)
    with pytest.raises(ValueError, match="stations must be at least 2 increasing"):
        AdaptivePilots.choose(sob, [0.4, 0.2, 1.0])
    with pytest.raises(ValueError, match="candidates must be distinct stations strictly "
                                         "between 0.2 and 1"):
        AdaptivePilots.choose(sob, STATIONS, candidates=(0.1, 0.5))
    with pytest.raises(ValueError, match="candidates must be distinct"):
        AdaptivePilots.choose(sob, STATIONS, candidates=(0.4, 0.5))
    with pytest.raises(ValueError, match="sobol must have at least 8 variables"):
        AdaptivePilots.choose(_sobol(np.full(5, 0.1)), STATIONS)
    with pytest.raises(ValueError, match=r"`n_select` must be an integer in \[1, 24\]"):
        AdaptivePilots.choose(sob, STATIONS, n_select=25)
    with pytest.raises(ValueError, match="min_spacing must be a non-negative fraction of the "
                                         "semispan, got -0.1"):
        AdaptivePilots.choose(sob, STATIONS, min_spacing=-0.1)
    with pytest.raises(ValueError, match="data must hold the stations, scores and chosen"):
        AdaptivePilots.from_dict({"stations": [0.3], "chosen": []})
