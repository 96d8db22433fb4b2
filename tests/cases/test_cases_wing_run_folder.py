import json

import pytest

pytest.importorskip("openaerostruct")

from omffd.cases.wing_budget import WingBudget  # noqa: E402
from omffd.cases.wing_run_folder import WingRunFolder  # noqa: E402
from omffd.cases.wing_study import WingStudy  # noqa: E402

TINY = WingBudget("tiny", n_initial=6, coarse_infill=2, fine_infill=2, batch_size=2, n_start=1,
                  infill_pop_size=12, infill_generations=4, sobol_samples=16,
                  reference_maxiter=0)


def _manifest(out):
    return json.loads((out / "run.json").read_text())


def _forget_the_form(out):
    """Rewrite run.json as a version that did not keep the surrogate constraint form did."""
    manifest = _manifest(out)
    del manifest["surrogate_constraints"]
    (out / "run.json").write_text(json.dumps(manifest))


def _record_coarse_setup(study):
    """Write the coarse level's recorder file as a started run does (its metadata, no case)."""
    prob = study.build_coarse()
    prob.setup()
    prob.final_setup()
    prob.cleanup()


def test_a_restart_with_another_surrogate_constraint_form_is_refused(tmp_path):
    out = tmp_path / "run"
    WingStudy(out, TINY, seed=1, surrogate_constraints="ks")
    assert _manifest(out)["surrogate_constraints"] == "ks"
    with pytest.raises(ValueError, match=r"cannot restart: the run in .* has "
                                         r"surrogate_constraints 'ks', not 'station'; continue "
                                         r"it with WingStudy\(surrogate_constraints='ks'\)"):
        WingStudy(out, TINY, seed=1, restart=True)
    again = WingStudy(out, TINY, seed=1, restart=True, surrogate_constraints="ks")
    assert again.surrogate_constraints == "ks"
    # with the paper's set the form constrains nothing: any restart is accepted
    paper = tmp_path / "paper"
    WingStudy(paper, TINY, seed=1, constraints="paper")
    WingStudy(paper, TINY, seed=1, constraints="paper", restart=True,
              surrogate_constraints="min")
    assert _manifest(paper)["surrogate_constraints"] == "station"


@pytest.mark.parametrize("form", ["min", "station"])
def test_an_older_folder_is_read_as_the_form_its_recorder_files_show(tmp_path, form):
    out = tmp_path / "run"
    _record_coarse_setup(WingStudy(out, TINY, seed=1, surrogate_constraints=form))
    _forget_the_form(out)
    other = "ks"
    with pytest.raises(ValueError, match=rf"has surrogate_constraints '{form}' \(read from its "
                                         rf"recorder file coarse.0.sql: the run predates "
                                         rf"run.json keeping the form\), not '{other}'"):
        WingStudy(out, TINY, seed=1, restart=True, surrogate_constraints=other)
    assert "surrogate_constraints" not in _manifest(out)        # a refused restart writes nothing
    WingStudy(out, TINY, seed=1, restart=True, surrogate_constraints=form)
    assert _manifest(out)["surrogate_constraints"] == form


def test_an_older_folder_with_nothing_recorded_takes_the_form_given(tmp_path):
    out = tmp_path / "run"
    WingStudy(out, TINY, seed=1)                               # run.json only
    _forget_the_form(out)
    WingStudy(out, TINY, seed=1, restart=True, surrogate_constraints="min")
    assert _manifest(out)["surrogate_constraints"] == "min"


def test_an_unknown_form_is_named():
    with pytest.raises(ValueError, match=r"surrogate_constraints must be one of \['station', "
                                         r"'ks', 'min'\], got 'mean'"):
        WingRunFolder("/nonexistent", TINY, 0, "design", "strip", surrogate_constraints="mean")
