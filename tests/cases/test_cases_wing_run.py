import contextlib
import csv
import json
import os
import re
import stat

import numpy as np
import pytest

pytest.importorskip("openaerostruct")
pytest.importorskip("meshio")

import openmdao.api as om  # noqa: E402

from omffd.cases import wing_run  # noqa: E402
from omffd.cases.wing_budget import WingBudget  # noqa: E402
from omffd.cases.wing_study import WingStudy  # noqa: E402
from omffd.cli import main  # noqa: E402
from omffd.opt.surrogate_driver import SurrogateDriver  # noqa: E402

TINY = WingBudget("tiny", n_initial=6, coarse_infill=2, fine_infill=2, batch_size=2, n_start=1,
                  infill_pop_size=12, infill_generations=4, sobol_samples=0,
                  reference_maxiter=0)


def _cases(path):
    return om.CaseReader(str(path)).list_cases("driver", recurse=False, out_stream=None)


def _table(path):
    with open(path) as f:
        return list(csv.DictReader(f))


@contextlib.contextmanager
def _interrupted_at(cls, name, nth, counted=lambda self: True):
    """Run the block with ``cls.name`` raising KeyboardInterrupt at its `nth` counted call.

    The block must end on that interruption; the method is put back afterwards.
    """
    original, calls = getattr(cls, name), {"n": 0}

    def interrupted(self, *args):
        if counted(self):
            calls["n"] += 1
            if calls["n"] == nth:
                raise KeyboardInterrupt
        return original(self, *args)

    setattr(cls, name, interrupted)
    try:
        with pytest.raises(KeyboardInterrupt):
            yield
    finally:
        setattr(cls, name, original)


def test_quick_run_writes_the_results_folder_and_refuses_to_overwrite_it(tmp_path, capsys):
    out = tmp_path / "wing"
    assert main(["wing", "--budget", "quick", "--out", str(out), "--no-progress"]) == 0
    printed = capsys.readouterr()
    assert "| DLR-F4 baseline (trimmed) |" in printed.out and "Gradient-based" in printed.out
    assert "reused. Best feasible design: sample" in printed.err   # two sentences
    for name in ("table3.md", "table3.csv", "summary.json", "run.json", "fig21_history.png",
                 "fig22_planform.png", "fig24_loading.png", "coarse.0.sql", "fine.0.sql",
                 "reference.sql", "surfaces/baseline.vtu", "surfaces/coarse.vtu",
                 "surfaces/fine.vtu", "surfaces/gradient.vtu"):
        assert (out / name).is_file(), name
    umask = os.umask(0)
    os.umask(umask)
    for name in ("table3.md", "table3.csv", "summary.json", "run.json", "fig21_history.png",
                 "surfaces/fine.vtu"):  # new files get the usual mode, not mkstemp's 0600
        assert stat.S_IMODE((out / name).stat().st_mode) == 0o666 & ~umask, name
    rows = _table(out / "table3.csv")
    names = [r["design"].split()[0] for r in rows]
    assert names == ["DLR-F4", "Coarser", "Finer", "Gradient-based"]
    summary = json.loads((out / "summary.json").read_text())
    budget = WingBudget.named("quick")
    coarse_cases, fine_cases = _cases(out / "coarse.0.sql"), _cases(out / "fine.0.sql")
    assert len(coarse_cases) == budget.coarse_evaluations
    assert len(fine_cases) == budget.fine_infill
    for row, entry in zip(rows, summary["table"]):
        assert float(row["CD"]) == entry["CD"]                          # csv = json
        assert abs(entry["volume_ratio"] - 1.0) <= 1e-10               # volume held
        assert entry["CD"] == pytest.approx(entry["CDw"] + entry["CDv"] + entry["CDi"])
    # every row that is infeasible, not better than the baseline or stopped on a limit says so
    md_rows = [line for line in (out / "table3.md").read_text().splitlines()
               if line.startswith("| ") and "Evaluations" not in line][:4]
    ref = summary["reference"]
    for row, entry, md in zip(rows, summary["table"], md_rows):
        design = summary["designs"][entry["key"]]          # the default design constraints too
        feasible = (entry["CL"] >= 0.5 - 1e-6 and design["thickness_min"] >= 1.0 - 1e-6
                    and design["le_radius_min"] >= 0.9 - 1e-6)
        better = None if entry["key"] == "baseline" else entry["CD"] < summary["table"][0]["CD"]
        assert (entry["feasible"], entry["better_than_baseline"]) == (feasible, better)
        assert ("infeasible: " in entry["notes"]) == (not feasible)
        assert ("not better than the baseline" in entry["notes"]) == (better is False)
        if entry["key"] == "gradient":
            assert entry["stopped_on_limit"] == (not ref["success"])
        assert bool(entry["notes"]) == (not feasible or better is False
                                        or entry["stopped_on_limit"])
        assert row["notes"] == entry["notes"] and md.endswith(f"| {entry['notes']} |")
    # four SLSQP iterations from the baseline do not converge: the row and the log say so
    assert ref["iterations"] == 4 and not ref["success"]
    assert "SLSQP stopped at its iteration limit (4) before converging" in \
        summary["table"][3]["notes"]
    assert "gradient-based reference (SLSQP) stopped at its iteration limit (4) before " \
        "converging: C_D" in printed.err
    base, coarse, fine = summary["table"][:3]
    assert base["CL"] == pytest.approx(0.5, abs=1e-9)
    assert coarse["CL"] >= 0.5 - 1e-6 and fine["CL"] >= 0.5 - 1e-6
    # the fine level starts from every coarse sample: no worse, up to the round-off of the
    # same geometry built through the finer parameterization
    assert fine["CD"] <= coarse["CD"] * (1.0 + 1e-12)
    # the coarse optimum re-evaluated through the fine parameterization is the best feasible
    # of the recorded samples and the trimmed baseline (the level's prior sample)
    reader = om.CaseReader(str(out / "coarse.0.sql"))
    recorded = [reader.get_case(c) for c in coarse_cases]
    lower = {"CL": 0.5, "thickness_ratio": 1.0, "le_radius_ratio": 0.9}   # every station

    def feasible(case):
        cons = case.get_constraints()
        assert set(cons) == set(lower)
        return all(np.all(np.ravel(cons[k]) >= low - 1e-6) for k, low in lower.items())

    best = min([float(c.get_objectives()["CD_counts"][0]) for c in recorded if feasible(c)]
               + [base["CD"]])
    assert coarse["CD"] == pytest.approx(best, rel=1e-10)
    import meshio

    mesh = meshio.read(out / "surfaces" / "gradient.vtu")
    assert mesh.cells_dict["triangle"].shape[1] == 3 and "displacement" in mesh.point_data
    # the folder is not overwritten, and a foreign non-empty folder is not used
    assert main(["wing", "--budget", "quick", "--out", str(out)]) == 1
    assert "already holds a wing run; continue it with --restart" in capsys.readouterr().err
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "mine.txt").write_text("keep")
    assert main(["wing", "--budget", "quick", "--out", str(tmp_path / "other")]) == 1
    assert "exists and is not empty" in capsys.readouterr().err
    assert (tmp_path / "other" / "mine.txt").read_text() == "keep"


def test_interrupted_run_restarts_to_the_same_table_evaluating_nothing_twice(tmp_path):
    fresh = WingStudy(tmp_path / "a", TINY, seed=3, progress=False).run()
    with _interrupted_at(SurrogateDriver, "_evaluate", 4):   # in the Latin hypercube
        WingStudy(tmp_path / "b", TINY, seed=3, progress=False).run()
    with pytest.raises(ValueError, match="has seed 3, not 4"):
        WingStudy(tmp_path / "b", TINY, seed=4, restart=True)
    again = WingStudy(tmp_path / "b", TINY, seed=3, restart=True, progress=False).run()
    first = _cases(tmp_path / "b" / "coarse.0.sql")
    second = _cases(tmp_path / "b" / "coarse.1.sql")
    assert len(first) == 3 and len(first) + len(second) == TINY.coarse_evaluations
    assert len(_cases(tmp_path / "b" / "fine.0.sql")) == TINY.fine_infill
    for a, b in zip(fresh.designs, again.designs):
        assert a["name"] == b["name"]
        for key in ("CD", "CDw", "CDv", "CDi", "CL", "alpha"):
            assert a[key] == pytest.approx(b[key], rel=1e-12, abs=1e-12), (a["name"], key)
    np.testing.assert_allclose(fresh.designs[2]["pilot_disp"], again.designs[2]["pilot_disp"])


def test_design_constraints_hold_in_every_level_and_the_paper_set_has_only_the_lift(tmp_path):
    design = WingStudy(tmp_path / "d", TINY, seed=1, progress=False)
    assert design.constraints == "design" and design.wave_drag == "strip"   # the defaults
    result = design.run()
    case = om.CaseReader(str(tmp_path / "d" / "coarse.0.sql")).get_case(
        _cases(tmp_path / "d" / "coarse.0.sql")[0])
    cons = case.get_constraints()        # the surrogate levels model every station's ratio
    assert set(cons) == {"CL", "thickness_ratio", "le_radius_ratio"}
    assert np.size(cons["thickness_ratio"]) == 14 and np.size(cons["le_radius_ratio"]) == 7
    for d in result.designs:
        assert {"thickness_min", "le_radius_min"} <= set(d)
        if d["name"] == "baseline":
            assert d["thickness_min"] == pytest.approx(1.0, abs=1e-12)
        else:                                 # the best feasible sample of a level
            assert d["thickness_min"] >= 1.0 - 1e-9 and d["le_radius_min"] >= 0.9 - 1e-9
    with pytest.raises(ValueError, match="has constraints 'design', not 'paper'"):
        WingStudy(tmp_path / "d", TINY, seed=1, restart=True, constraints="paper")
    paper = WingStudy(tmp_path / "p", TINY, seed=1, progress=False, constraints="paper",
                      wave_drag="oas")
    prob = paper.build_coarse()
    prob.setup()
    prob.final_setup()
    assert list(prob.model.get_constraints()) == ["CL"]
    assert "thickness_min" not in dict(prob.model.list_outputs(prom_name=True,
                                                               out_stream=None))
    with pytest.raises(ValueError, match=r"wave_drag must be one of \['strip', 'oas'\]"):
        WingStudy(tmp_path / "q", TINY, wave_drag="korn")


@pytest.mark.parametrize("form, names", [("ks", ("thickness_ks", "le_radius_ks")),
                                         ("min", ("thickness_min", "le_radius_min"))])
def test_the_surrogate_levels_may_constrain_the_aggregates_instead(tmp_path, form, names):
    study = WingStudy(tmp_path / form, TINY, seed=1, progress=False,
                      surrogate_constraints=form)
    prob = study.build_coarse()
    prob.setup()
    prob.final_setup()
    cons = prob.model.get_constraints()
    assert list(cons) == ["CL", *names]
    assert [cons[n]["lower"] for n in names] == [1.0, 0.9]
    prior = study._prior_from({"alpha": -0.7, "CD": 225.9, "CL": 0.5, names[0]: 1.0,
                               names[1]: 0.99})
    np.testing.assert_array_equal(prior["c"], [[0.5, 1.0, 0.99]])
    with pytest.raises(ValueError, match=r"surrogate_constraints must be one of \['station', "
                                         r"'ks', 'min'\]"):
        WingStudy(tmp_path / "bad", TINY, surrogate_constraints="kinked")


def test_cli_help_ctrl_c_and_input_errors(tmp_path, capsys, monkeypatch):
    assert main(["wing", "--help"]) == 0
    text = capsys.readouterr().out
    for option in ("--budget", "--out", "--seed", "--restart", "--no-reference", "81 + 80 + 80",
                   "--constraints", "--wave-drag", "table3.md", 'pip install "omffd[aero]"'):
        assert option in text
    assert main(["wing", "--budget", "huge"]) == 2                  # a usage error
    assert "invalid choice: 'huge'" in capsys.readouterr().err
    assert main(["wing", "--seed", "-1", "--out", str(tmp_path / "x")]) == 1
    assert "--seed must be a non-negative integer" in capsys.readouterr().err
    assert main(["wing", "--restart", "--out", str(tmp_path / "none")]) == 1
    assert "holds no wing run" in capsys.readouterr().err

    def stop(self):
        raise KeyboardInterrupt

    monkeypatch.setattr(WingStudy, "run", stop)
    assert main(["wing", "--budget", "quick", "--out", str(tmp_path / "y")]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].endswith(
        f"omffd wing --budget quick --seed 0 --constraints design --wave-drag strip --out "
        f"{tmp_path / 'y'} --restart")
    monkeypatch.setattr(wing_run, "_importable", lambda name: name != "openaerostruct")
    assert main(["wing", "--out", str(tmp_path / "z")]) == 1
    assert 'openaerostruct not installed; the wing run needs the aero extra: pip install ' \
           '"omffd[aero]"' in capsys.readouterr().err


REF2 = WingBudget("tiny-ref", n_initial=6, coarse_infill=2, fine_infill=2, batch_size=2,
                  n_start=1, infill_pop_size=12, infill_generations=4, sobol_samples=0,
                  reference_maxiter=3)


def test_restart_after_an_interrupted_reference_runs_no_model_on_unset_values(tmp_path):
    import warnings

    from omffd.cases.wing_reference import ReferenceDriver

    with _interrupted_at(ReferenceDriver, "_gradfunc", 2):
        WingStudy(tmp_path / "run", REF2, seed=1, progress=False).run()
    assert (tmp_path / "run" / "reference.sql").is_file()
    # the restart reuses every sample of both levels: before the fix the levels' problems ran
    # OpenAeroStruct's off-objective components on the never-computed mesh (0/0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        again = WingStudy(tmp_path / "run", REF2, seed=1, restart=True, progress=False).run()
    runtime = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]
    assert runtime == []
    assert (tmp_path / "run" / "reference.interrupted.sql").is_file()
    assert again.reference["iterations"] <= REF2.reference_maxiter
    assert [d["name"] for d in again.designs][-1] == "gradient"


def test_reference_shows_a_progress_bar_of_its_iterations(tmp_path, capsys):
    study = WingStudy(tmp_path / "run", REF2, seed=0, progress="always")
    ref = study.run_reference(-0.74)
    err = capsys.readouterr().err
    bars = [line for line in err.replace("\r", "\n").splitlines() if line.startswith("gradient:")]
    assert bars, err
    last = bars[-1]
    assert f"{ref['iterations']}/{REF2.reference_maxiter} [" in last
    assert re.search(r"it/s|s/it", last) and re.search(r"CD \d+(\.\d+)? CL 0\.\d+", last)
    assert ref["verdict"] in ("stopped at its iteration limit (3) before converging",
                              f"converged in {ref['iterations']} iterations")


def test_same_table_to_the_last_digit_whatever_the_thread_counts(tmp_path):
    import subprocess
    import sys

    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    tables = []
    for blas, ours in (("1", "1"), ("2", "2")):
        env = {**os.environ, "PYTHONPATH": root, "OPENBLAS_NUM_THREADS": blas,
               "OMFFD_NUM_THREADS": ours, "MPLBACKEND": "Agg"}
        out = tmp_path / f"blas{blas}"
        done = subprocess.run([sys.executable, "-m", "omffd", "wing", "--budget", "quick",
                               "--out", str(out), "--no-progress"], env=env,
                              capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stderr
        summary = json.loads((out / "summary.json").read_text())
        tables.append(((out / "table3.csv").read_text(), summary["table"], summary["designs"]))
    assert tables[0] == tables[1]


def test_folder_and_restart_errors_are_one_plain_sentence(tmp_path, capsys, monkeypatch):
    (tmp_path / "afile").write_text("")
    assert main(["wing", "--budget", "quick", "--out", str(tmp_path / "afile" / "x")]) == 1
    err = capsys.readouterr().err.strip()
    assert err == (f"omffd wing: error: cannot use {str(tmp_path / 'afile' / 'x')!r} as the "
                   f"results folder: {str(tmp_path / 'afile')!r} is a file, not a folder; "
                   "choose another --out")

    def refused(path, exist_ok=False):
        raise PermissionError(13, "Permission denied", path)

    monkeypatch.setattr(os, "makedirs", refused)
    assert main(["wing", "--budget", "quick", "--out", str(tmp_path / "new")]) == 1
    err = capsys.readouterr().err.strip()
    assert "Errno" not in err and len(err.splitlines()) == 1
    assert f"{str(tmp_path)!r} does not let omffd create folders in it" in err
    monkeypatch.undo()
    WingStudy(tmp_path / "run", "quick", seed=0)             # a run.json, nothing run
    assert main(["wing", "--budget", "default", "--out", str(tmp_path / "run"),
                 "--restart"]) == 1
    err = capsys.readouterr().err.strip()
    assert err == (f"omffd wing: error: cannot restart: the run in "
                   f"{str(tmp_path / 'run')!r} has budget quick, not default; continue it "
                   "with --budget quick")
    manifest = json.loads((tmp_path / "run" / "run.json").read_text())
    manifest["budget"]["n_initial"] = 10                      # as if the budget had changed
    (tmp_path / "run" / "run.json").write_text(json.dumps(manifest))
    with pytest.raises(ValueError, match=r"has budget quick with n_initial 10 where this "
                                         r"version's has 12; continue it with the omffd "):
        WingStudy(tmp_path / "run", "quick", seed=0, restart=True)


def test_without_gradients_the_fine_level_starts_with_the_budgets_axial_design(tmp_path,
                                                                                monkeypatch):
    import dataclasses

    from omffd.cases import wing_study

    budget = dataclasses.replace(TINY, name="tiny-axial", fine_infill=4, new_direction_step=0.1,
                                 fine_options={"batch_size": 1})
    study = WingStudy(tmp_path / "w", budget, seed=1, progress=False, reference=False)
    res = study.run()
    coarse, fine = res.levels.levels
    assert study.build_fine().driver.options["batch_size"] == 1      # the fine options
    lower = np.r_[study.fine.lower, wing_study.ALPHA_BOUNDS[0]]
    upper = np.r_[study.fine.upper, wing_study.ALPHA_BOUNDS[1]]
    centre = fine.x_model[fine.source == "prior"][coarse.best_index]
    moved = []
    for x in fine.x_model[fine.source == "evaluated"]:     # the 4 evaluations: axial points
        (j,) = np.flatnonzero(np.abs(x - centre) > 1e-12)   # one variable each
        step = abs(x[j] - centre[j]) / (upper[j] - lower[j])
        assert step == pytest.approx(0.1, rel=1e-9) or x[j] in (lower[j], upper[j])
        moved.append(j)
    assert moved[0] == moved[1] and moved[2] == moved[3] and moved[0] != moved[2]
    assert 8 <= min(moved) and max(moved) < 16   # coordinates of the pilots the fine level adds
    # interrupted inside the design, the restart replays it: the same points, none run twice
    with _interrupted_at(SurrogateDriver, "_evaluate", 3,
                         lambda driver: driver.options["progress_label"] == "fine"):
        WingStudy(tmp_path / "b", budget, seed=1, progress=False, reference=False).run()
    again = WingStudy(tmp_path / "b", budget, seed=1, restart=True, progress=False,
                      reference=False).run().levels.levels[1]
    assert len(_cases(tmp_path / "b" / "fine.0.sql")) == 2
    assert len(_cases(tmp_path / "b" / "fine.1.sql")) == 2
    np.testing.assert_array_equal(again.x_model[again.source != "prior"],
                                  fine.x_model[fine.source == "evaluated"])
    # with gradients the mapped samples' derivatives inform the new directions: no design
    seen = {}

    class Capture(wing_study.HierarchicalOptimization):
        def __init__(self, levels, **kwargs):
            seen.update(kwargs)
            raise KeyboardInterrupt

    monkeypatch.setattr(wing_study, "HierarchicalOptimization", Capture)
    for gradients, want in ((False, 0.1), (True, None)):
        with pytest.raises(KeyboardInterrupt):
            WingStudy(tmp_path / f"g{gradients}", budget, gradients=gradients,
                      progress=False).run_levels()
        assert seen["new_direction_step"] == want
