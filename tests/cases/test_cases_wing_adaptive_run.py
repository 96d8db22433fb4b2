import json

import numpy as np
import pytest

pytest.importorskip("openaerostruct")
pytest.importorskip("meshio")

import openmdao.api as om  # noqa: E402

from omffd.cases.wing_adaptive import AdaptivePilots  # noqa: E402
from omffd.cases.wing_budget import WingBudget  # noqa: E402
from omffd.cases.wing_study import WingStudy  # noqa: E402
from omffd.cli import main  # noqa: E402
from omffd.opt.surrogate_driver import SurrogateDriver  # noqa: E402

TINY = WingBudget("tiny", n_initial=6, coarse_infill=2, fine_infill=4, batch_size=2, n_start=1,
                  infill_pop_size=12, infill_generations=4, sobol_samples=16,
                  reference_maxiter=0)
#: The coarse wing's stations (20 % fixed, the DLR-F4's kink, the tip) and the candidates.
CANDIDATES = (0.3, 0.5, 0.6, 0.7, 0.8, 0.9)


def _summary(out):
    with open(out / "summary.json") as f:
        return json.load(f)


def _expected_scores(sobol_total, kink):
    """The rule of AdaptivePilots.choose written out: per edge and direction, linear in span."""
    scores = {}
    for edge in ("LE", "TE"):
        for d in ("x", "z"):
            at = [0.0, max(sobol_total[f"{edge} 40% {d}"], 0.0),
                  max(sobol_total[f"{edge} 100% {d}"], 0.0)]
            for eta in CANDIDATES:
                if eta < kink:
                    w = (eta - 0.2) / (kink - 0.2)
                    scores[f"{edge} {100 * eta:.0f}% {d}"] = w * at[1]
                else:
                    w = (eta - kink) / (1.0 - kink)
                    scores[f"{edge} {100 * eta:.0f}% {d}"] = (1 - w) * at[1] + w * at[2]
    return scores


def test_quick_adaptive_run_chooses_its_fine_pilots_by_the_coarse_significance(tmp_path, capsys):
    out = tmp_path / "adaptive"
    assert main(["wing", "--budget", "quick", "--levels", "adaptive", "--out", str(out),
                 "--no-progress", "--no-reference"]) == 0
    printed = capsys.readouterr().out
    assert "levels adaptive" in printed and "Adaptive fine level: " in printed
    summary = _summary(out)
    assert summary["fine_level"] == "adaptive"
    coarse, fine = summary["levels"]
    chosen, scores = summary["adaptive"]["chosen"], summary["adaptive"]["scores"]
    assert len(chosen) == 8 and len(scores) == 24
    # the fine level's variables: the coarse ones, the chosen candidates, the angle of attack
    assert fine["variables"][:8] == coarse["variables"][:8] and fine["variables"][-1] == "alpha"
    assert sorted(fine["variables"][8:-1]) == sorted(chosen)
    # the scores follow from the coarse indices by the documented rule; the 8 best are chosen
    from omffd.aero.wing_geometry import WingGeometry

    wing = WingGeometry.dlr_f4()
    kink = float((wing.sections.y[2] - wing.sections.y[0]) / wing.semispan)
    expected = _expected_scores(coarse["sobol_total"], kink)
    assert scores.keys() == expected.keys()
    np.testing.assert_allclose([scores[k] for k in expected], list(expected.values()),
                               rtol=1e-12, atol=1e-15)
    # the 8 best that keep a lattice layer (0.151 of the semispan) from every other pilot of
    # their edge and direction: on this wing the human choice, the pilots at 60 % and 80 %
    skipped = summary["adaptive"]["skipped"]
    assert summary["adaptive"]["min_spacing"] == pytest.approx(1.06 / 7, rel=1e-12)
    assert sorted(chosen) == sorted(f"{e} {s}% {d}" for e in ("LE", "TE") for s in (60, 80)
                                    for d in ("x", "z"))
    assert min(scores[c] for c in chosen) >= max(
        (v for k, v in scores.items() if k not in chosen and k not in skipped), default=0.0)
    assert sorted(skipped) == sorted(k for k in scores if k not in chosen)
    # the fine level started from every coarse sample and evaluated its own infill only
    assert fine["n_prior"] == coarse["n_evaluations"] + coarse["n_prior"]
    assert fine["n_evaluations"] == WingBudget.named("quick").fine_infill
    assert [row["key"] for row in summary["table"]] == ["baseline", "coarse", "fine"]
    assert set(summary["designs"]["fine"]["pilot_disp"]) == set(fine["variables"][:-1])
    table = (out / "fine_pilots.md").read_text()
    assert table.count("| yes |") == 8
    assert all(f"| {k} | {scores[k]:.4f} |  | {why} |" in table for k, why in skipped.items())
    # a restart must keep the levels it started with
    with pytest.raises(ValueError, match=r"has levels 'adaptive', not 'human'; continue it "
                                         r"with --levels adaptive"):
        WingStudy(out, "quick", restart=True)


def test_adaptive_levels_need_the_sobol_indices_and_a_known_name(tmp_path):
    budget = WingBudget("nosobol", n_initial=6, coarse_infill=2, fine_infill=2,
                        sobol_samples=0)
    with pytest.raises(ValueError, match="levels 'adaptive' needs the coarse Sobol indices; "
                                         "budget nosobol has sobol_samples 0"):
        WingStudy(tmp_path / "a", budget, levels="adaptive")
    with pytest.raises(ValueError, match=r"levels must be one of \['human', 'adaptive'\], "
                                         "got 'auto'"):
        WingStudy(tmp_path / "b", "quick", levels="auto")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_interrupted_adaptive_run_restarts_with_the_choice_it_made(tmp_path, monkeypatch):
    fresh_study = WingStudy(tmp_path / "a", TINY, seed=2, progress=False, levels="adaptive")
    fresh = fresh_study.run()
    original = SurrogateDriver._evaluate

    def interrupted(self, xs):
        if self.options["progress_label"] == "fine":        # in the fine level's infill
            raise KeyboardInterrupt
        return original(self, xs)

    monkeypatch.setattr(SurrogateDriver, "_evaluate", interrupted)
    with pytest.raises(KeyboardInterrupt):
        WingStudy(tmp_path / "b", TINY, seed=2, progress=False, levels="adaptive").run()
    monkeypatch.setattr(SurrogateDriver, "_evaluate", original)

    def not_again(*args, **kwargs):
        raise AssertionError("the restart chose the fine level again")

    monkeypatch.setattr(AdaptivePilots, "choose", not_again)     # the recorded choice is used
    study = WingStudy(tmp_path / "b", TINY, seed=2, restart=True, progress=False,
                      levels="adaptive")
    again = study.run()
    assert study.adaptive.chosen == fresh_study.adaptive.chosen
    assert study.fine.names == fresh_study.fine.names
    fine_cases = sum(len(om.CaseReader(str(tmp_path / "b" / f)).list_cases(
        "driver", recurse=False, out_stream=None)) for f in ("fine.0.sql", "fine.1.sql"))
    assert fine_cases == TINY.fine_infill
    for a, b in zip(fresh.designs, again.designs, strict=True):
        assert a["name"] == b["name"]
        assert a["CD"] == pytest.approx(b["CD"], rel=1e-12, abs=1e-12), a["name"]
