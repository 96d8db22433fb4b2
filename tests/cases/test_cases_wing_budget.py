import pytest

from omffd.cases.wing_budget import BUDGETS, WingBudget


def test_named_budgets_and_the_paper_counts():
    paper = WingBudget.named("paper")
    assert (paper.n_initial, paper.coarse_infill, paper.fine_infill) == (81, 80, 80)
    assert paper.coarse_evaluations == 161
    assert sorted(BUDGETS) == ["default", "paper", "quick"]
    q, d = BUDGETS["quick"], BUDGETS["default"]
    assert q.coarse_evaluations + q.fine_infill < d.coarse_evaluations + d.fine_infill


def test_budget_errors_name_the_field():
    with pytest.raises(ValueError, match="budget must be one of"):
        WingBudget.named("huge")
    with pytest.raises(ValueError, match="budget batch_size must be an integer >= 1"):
        WingBudget("x", n_initial=10, coarse_infill=0, fine_infill=0, batch_size=0)
    with pytest.raises(ValueError, match="n_initial must be >= 3"):
        WingBudget("x", n_initial=2, coarse_infill=0, fine_infill=0)
    with pytest.raises(ValueError, match="fine_surrogate must be 'KRG' or 'KPLS'"):
        WingBudget("x", n_initial=5, coarse_infill=0, fine_infill=0, fine_surrogate="RBF")
    with pytest.raises(ValueError, match="reference_maxiter must be an integer >= 0"):
        WingBudget("x", n_initial=5, coarse_infill=0, fine_infill=0, reference_maxiter=1.5)


def test_budget_and_study_errors_write_plain_numbers(tmp_path):
    import numpy as np

    from omffd.cases.wing_study import WingStudy

    with pytest.raises(ValueError, match=r"budget n_initial must be an integer >= 1, got 12$"):
        WingBudget(name="mine", n_initial=np.int64(12), coarse_infill=4, fine_infill=4)
    with pytest.raises(ValueError, match=r"seed must be a non-negative integer, got 3$"):
        WingStudy(tmp_path / "run", "quick", seed=np.int64(3))
    assert not (tmp_path / "run").exists()


def test_the_coarse_options_of_the_budgets_are_checked_and_reach_the_coarse_driver(tmp_path):
    from omffd.cases.wing_budget import COARSE_OPTIONS

    # a budget's options are its own copy: changing them changes no other budget
    mine = WingBudget.named("default")
    mine.coarse_options["batch_schedule"][0][1] = 7
    assert WingBudget.named("paper").coarse_options["batch_schedule"][0][1] == 1
    assert WingBudget.named("default").coarse_options["batch_schedule"][0][1] == 1
    assert COARSE_OPTIONS["batch_schedule"][0][1] == 1
    assert hash(mine) == hash(WingBudget.named("default"))  # hashable, as before the options
    with pytest.raises(ValueError, match=r"budget coarse_options must be a dict of driver "
                                         r"options, got \[1\]"):
        WingBudget("x", n_initial=5, coarse_infill=0, fine_infill=0, coarse_options=[1])
    with pytest.raises(ValueError, match="Option `batch_schedule`: entry 0 has size 0"):
        WingBudget("x", n_initial=5, coarse_infill=0, fine_infill=0,
                   coarse_options={"batch_schedule": [[0.0, 0]]})
    with pytest.raises(TypeError, match="Unknown option `batch_plan`"):
        WingBudget("x", n_initial=5, coarse_infill=0, fine_infill=0,
                   coarse_options={"batch_plan": 1})
    pytest.importorskip("openaerostruct")
    from omffd.cases.wing_study import WingStudy

    mine = WingBudget("mine", n_initial=6, coarse_infill=4, fine_infill=2, n_start=1,
                      coarse_options={"batch_schedule": [[0.5, 1]], "first_point": "ei"})
    for gradients, want in ((False, ([[0.5, 1]], "ei")), (True, (None, "mean"))):
        study = WingStudy(tmp_path / f"run{gradients}", mine, gradients=gradients,
                          reference=False)
        coarse, fine = study.build_coarse().driver.options, study.build_fine().driver.options
        assert (coarse["batch_schedule"], coarse["first_point"]) == want
        assert (fine["batch_schedule"], fine["first_point"]) == (None, "mean")


def test_the_fine_options_and_the_axial_step_are_checked_and_kept_apart(tmp_path):
    from omffd.cases.wing_budget import FINE_OPTIONS

    mine = WingBudget.named("paper")
    mine.fine_options["batch_size"] = 7
    assert WingBudget.named("paper").fine_options["batch_size"] == 1 == FINE_OPTIONS["batch_size"]
    assert WingBudget.named("default").new_direction_step == 0.1
    assert WingBudget.named("quick").new_direction_step is None   # 4 fine evaluations only
    with pytest.raises(ValueError, match=r"budget fine_options must be a dict of driver "
                                         r"options, got 'x'"):
        WingBudget("x", n_initial=5, coarse_infill=0, fine_infill=0, fine_options="x")
    with pytest.raises(TypeError, match="Unknown option `batch`"):
        WingBudget("x", n_initial=5, coarse_infill=0, fine_infill=0, fine_options={"batch": 1})
    with pytest.raises(ValueError, match=r"budget fine_options must not set max_evaluations, "
                                         r"surrogate: the budget's counts, fine_surrogate"):
        WingBudget("x", n_initial=5, coarse_infill=0, fine_infill=0,
                   fine_options={"surrogate": "KRG", "max_evaluations": 3})
    with pytest.raises(ValueError, match=r"budget coarse_options must not set seed"):
        WingBudget("x", n_initial=5, coarse_infill=0, fine_infill=0, coarse_options={"seed": 1})
    for bad in (0.0, 1.5, True, "0.1"):
        with pytest.raises(ValueError, match=r"budget new_direction_step must be a number in "
                                             r"\(0, 1\] or None, got"):
            WingBudget("x", n_initial=5, coarse_infill=0, fine_infill=0, new_direction_step=bad)
    pytest.importorskip("openaerostruct")
    from omffd.cases.wing_study import WingStudy

    mine = WingBudget("mine", n_initial=6, coarse_infill=4, fine_infill=2, n_start=1,
                      fine_options={"first_point": "ei", "batch_size": 1})
    for gradients, want in ((False, ("ei", 1)), (True, ("mean", 4))):
        study = WingStudy(tmp_path / f"run{gradients}", mine, gradients=gradients,
                          reference=False)
        coarse, fine = study.build_coarse().driver.options, study.build_fine().driver.options
        assert (coarse["first_point"], coarse["batch_size"]) == ("mean", 4)
        assert (fine["first_point"], fine["batch_size"]) == want
