"""SurrogateDriver batches spread over 2 ranks: the samples and results of a serial run.

A batch of 8 samples (the initial design) on 2 ranks records 8 cases, once, in order, in one
file; an AnalysisError on rank 1 fails its sample only; the infill cycles give exactly the
serial run's samples; every model ends at the best design. ``self``: one Problem per rank on
COMM_SELF with ``evaluation_comm`` (mpi4py only); ``split``: one Problem on both processes,
``procs_per_model=1`` (petsc4py).
"""

import numpy as np
import pytest


@pytest.fixture(scope="module", params=["self", "split"])
def run(request):
    mode = request.param  # self: mpi4py only (petsc4py blocked); split: petsc4py
    job = request.getfixturevalue("mpi4py_only" if mode == "self" else "with_petsc")
    return mode, {"ranks": job[f"driver_{mode}"]}


def test_a_batch_of_8_on_2_ranks_records_8_cases_in_order_once(run):
    mode, out = run
    r0 = out["ranks"][0]["doe"]
    assert [c["name"] for c in r0["recorded"]] == [f"rank0:SurrogateDriver|{i}"
                                                   for i in range(8)]
    assert [c["x"] for c in r0["recorded"]] == r0["x"]  # each case holds its own sample
    assert r0["files"] == [f"{mode}_doe.sql"]  # one file, written by rank 0
    assert [rank["doe"]["evaluations_here"] for rank in out["ranks"]] == [4, 4]


def test_every_ranks_derivatives_are_recorded_with_their_case(run):
    _, out = run
    ranks = [r["gradients"] for r in out["ranks"]]
    r0 = ranks[0]
    assert [r["evaluations_here"] for r in ranks] == [4, 4]
    assert r0["n_gradients"] == 8 and r0["recorded_x"] == r0["x"]
    assert all(d is not None for d in r0["recorded"])  # rank 1's 4 cases too
    np.testing.assert_allclose([d[0] for d in r0["recorded"]], r0["df"], rtol=1e-14)
    np.testing.assert_allclose([d[1] for d in r0["recorded"]], r0["dc"], rtol=1e-14)
    # the analytic partials, not a copy of the recorded values: Branin's gradient at x
    x = np.array(r0["x"])
    h = x[:, 1] - 5.1 / (4 * np.pi**2) * x[:, 0] ** 2 + 5 / np.pi * x[:, 0] - 6
    df0 = 2 * h * (-5.1 / (2 * np.pi**2) * x[:, 0] + 5 / np.pi) - 10 * (
        1 - 1 / (8 * np.pi)) * np.sin(x[:, 0])
    np.testing.assert_allclose(np.array(r0["df"])[:, 0], df0, rtol=1e-12)
    for r in ranks:
        assert r["df"] == r0["df"]


def test_an_analysis_error_on_one_rank_fails_its_sample_and_not_the_batch(run):
    _, out = run
    r0 = out["ranks"][0]["doe"]
    assert [c["success"] for c in r0["recorded"]] == [True, False] + [True] * 6
    assert r0["recorded"][1]["msg"].endswith("solver diverged (evaluation 1 on rank 1)")
    assert r0["success"] == [True, False] + [True] * 6
    ok = np.array(r0["success"])
    np.testing.assert_array_equal(np.array(r0["f"])[ok], np.array(r0["serial_f"])[ok])
    assert r0["x"] == r0["serial_x"]


def test_parallel_cycles_give_the_serial_samples_and_every_rank_agrees(run):
    _, out = run
    ranks = [r["cycles"] for r in out["ranks"]]
    assert ranks[0]["x"] == ranks[0]["serial_x"] and ranks[0]["f"] == ranks[0]["serial_f"]
    assert len(ranks[0]["recorded"]) == 16
    assert [c["x"] for c in ranks[0]["recorded"]] == ranks[0]["x"]
    for r in ranks:
        assert r["x"] == ranks[0]["x"] and r["f"] == ranks[0]["f"]
        assert r["evaluations_here"] == 8
        assert r["final_f"] == r["best_f"]  # the best state reached every model
        assert r["message"].endswith("(restored).")


def test_errors_are_raised_on_every_rank(run):
    mode, out = run
    r0, r1 = (r["errors"] for r in out["ranks"])
    assert r1["runtime_error"].startswith("RuntimeError: 'branin' <class Branin>")
    assert r0["runtime_error"].startswith("CollectiveError: SurrogateDriver: evaluating a batch "
                                          "of 4 failed on rank 1: RuntimeError:")
    if mode == "self":
        for r in (r0, r1):
            assert r["recorder_on_rank0_only"].startswith(
                "ValueError: SurrogateDriver: attach the same recorders to the driver on every "
                "rank (ranks [1] have none)")
    else:
        for r in (r0, r1):
            assert r["ppm"] == ("ValueError: SurrogateDriver: procs_per_model=3 does not divide "
                                "the 2 processes of the Problem")
            assert r["evaluation_comm"].startswith("ValueError: SurrogateDriver: evaluation_comm "
                                                   "is for one Problem per rank")


def test_one_model_on_both_processes_evaluates_in_sequence(with_petsc):
    for r in with_petsc["driver_split"]:
        assert r["one_model"]["evaluations_here"] == 6  # every sample on both processes


def test_hierarchical_levels_spread_their_batches_too(mpi4py_only):
    ranks = [r["hierarchical"] for r in mpi4py_only["driver_self"]]
    for r in ranks:
        assert r["n_evaluations"] == 10
        assert r["evaluations_here"] == [3, 2]  # half of each level's samples on each rank
        assert r["level_f"] == ranks[0]["level_f"] and r["best_f"] == ranks[0]["best_f"]


def test_an_unseeded_run_uses_rank_0s_seed_everywhere_and_leaves_the_option_alone(run):
    _, out = run
    r0, r1 = (r["unseeded"] for r in out["ranks"])
    assert isinstance(r0["seed"], int) and r1["seed"] == r0["seed"]
    assert r1["x"] == r0["x"] and len(r0["x"]) == 10
    assert r0["option"] is None and r1["option"] is None
