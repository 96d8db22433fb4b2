"""The wing at two Mach numbers: the Pareto front of its drag at Mach 0.75 and 0.80.
===================================================================================

The DLR-F4 wing of Sec. V of the seed paper, with its coarse parameterization (8 pilot
variables, volume held), flies at two conditions that share one deformed geometry
(:class:`omffd.aero.WingMultiPointModel`): each has its own angle of attack and its own lift
constraint ``CL >= 0.5``, so there are 10 design variables (8 pilots, ``alpha_m075``,
``alpha_m080``) and two objectives, the drag in counts at Mach 0.75 and at Mach 0.80 (fixed
reference area). The surrogate driver finds their Pareto front with the expected hypervolume
improvement (30 Latin hypercube samples + 70 infill, batches of 4: 100 evaluations). As a
check on the front's end points, SLSQP with the analytic totals minimizes the drag at each
Mach number alone (9 variables, from the trimmed baseline); each optimum is then trimmed at
the other Mach number and drawn where it falls.

Prints the front, the end-point check and the hypervolume; writes ``wing_two_mach.png`` and
``wing_two_mach.json``. Run ``python examples/wing_two_mach.py [--out DIR] [--quick]`` (full:
a few minutes on two cores; ``--quick``: a small budget, well under a minute). Needs the
``aero`` extra (OpenAeroStruct).
"""

import argparse
import contextlib
import io
import json
import logging
import os
import pathlib
import time

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import openmdao.api as om  # noqa: E402

from omffd.aero import (  # noqa: E402
    WingGeometry,
    WingModel,
    WingMultiPointModel,
    WingParameterization,
)
from omffd.aero.wing_parameterization import ALPHA_BOUNDS  # noqa: E402
from omffd.cases.wing_evaluator import WingEvaluator  # noqa: E402
from omffd.io.atomic_file import AtomicFile  # noqa: E402
from omffd.opt import SurrogateDriver, hypervolume  # noqa: E402

POINTS = {"m075": 0.75, "m080": 0.80}
CL_MIN = 0.5
BUDGETS = {
    "full": {"n_initial": 30, "max_evaluations": 100, "infill_pop_size": 60,
             "infill_generations": 50, "slsqp_maxiter": 100},
    "quick": {"n_initial": 12, "max_evaluations": 16, "infill_pop_size": 24,
              "infill_generations": 10, "slsqp_maxiter": 3},
}


def pareto_problem(param, budget, ref_point, seed=0):
    """The two-objective problem and its surrogate driver."""
    prob = om.Problem(WingMultiPointModel(parameterization=param, points=POINTS), reports=False)
    model = prob.model
    model.add_design_var("pilot_disp", lower=param.lower, upper=param.upper, ref=0.01)
    for name in POINTS:
        model.add_design_var(f"alpha_{name}", lower=ALPHA_BOUNDS[0], upper=ALPHA_BOUNDS[1])
    for name in POINTS:
        model.add_objective(f"{name}.CD_counts")
        model.add_constraint(f"{name}.CL", lower=CL_MIN)
    prob.driver = SurrogateDriver(
        n_initial=budget["n_initial"], max_evaluations=budget["max_evaluations"], batch_size=4,
        infill_pop_size=budget["infill_pop_size"],
        infill_generations=budget["infill_generations"], n_start=1, sobol_samples=0,
        ref_point=list(ref_point), seed=seed, progress=False)
    return prob


def single_mach_optimum(param, mach, alpha0, maxiter):
    """SLSQP on the drag at one Mach number (8 pilots + alpha), analytic totals."""
    prob = om.Problem(WingModel(parameterization=param, mach=mach), reports=False)
    model = prob.model
    model.add_design_var("pilot_disp", lower=param.lower, upper=param.upper, ref=0.01)
    model.add_design_var("alpha", lower=ALPHA_BOUNDS[0], upper=ALPHA_BOUNDS[1])
    model.add_objective("CD_counts", ref=100.0)
    model.add_constraint("CL", lower=CL_MIN)
    prob.driver = om.ScipyOptimizeDriver(optimizer="SLSQP", tol=1e-9, maxiter=maxiter,
                                         disp=False)
    prob.setup()
    prob.set_val("alpha", alpha0, units="deg")
    with contextlib.redirect_stdout(io.StringIO()):   # OpenMDAO prints SLSQP's verdict
        prob.run_driver()
    res = prob.driver.result
    return {"pilot_disp": np.array(prob.get_val("pilot_disp")), "success": bool(res.success),
            "iterations": int(res.iter_count), "evaluations": int(res.model_evals),
            "gradients": int(res.deriv_evals)}


def trimmed(evaluators, x):
    """Drag (counts) and angle of attack of a geometry trimmed to CL = 0.5 at each Mach."""
    out = {}
    for name, ev in evaluators.items():
        alpha = ev.trim(x, CL_MIN)
        row = ev.evaluate(x, alpha)
        out[name] = {key: row[key] for key in ("CD", "CDw", "CDv", "CDi", "alpha", "area")}
    return out


def run(budget, seed=0):
    """Baseline, the surrogate front and the two single-Mach optima; a dict of results."""
    wing = WingGeometry.dlr_f4()
    param = WingParameterization.coarse(wing)
    evaluators = {name: WingEvaluator(param, mach=mach) for name, mach in POINTS.items()}
    base = trimmed(evaluators, np.zeros(param.n_dv))
    ref_point = [base[name]["CD"] for name in POINTS]      # the trimmed baseline's drag

    t0 = time.perf_counter()
    prob = pareto_problem(param, budget, ref_point, seed)
    prob.setup()
    prob.run_driver()
    t_front = time.perf_counter() - t0
    res = prob.driver.optimization_result
    ends = {}
    for i, name in zip((0, -1), POINTS):   # least CD at 0.75, least CD at 0.80
        d = res.pareto_design(i)
        ends[name] = {"pilot_disp": d["pilot_disp"], "f": res.pareto_f[i].tolist(),
                      "trimmed": trimmed(evaluators, d["pilot_disp"])}

    singles, t_single = {}, {}
    for name, mach in POINTS.items():
        t0 = time.perf_counter()
        opt = single_mach_optimum(param, mach, base[name]["alpha"], budget["slsqp_maxiter"])
        opt["trimmed"] = trimmed(evaluators, opt["pilot_disp"])
        singles[name] = opt
        t_single[name] = time.perf_counter() - t0
    return {"wing": wing, "param": param, "evaluators": evaluators, "base": base,
            "ref_point": ref_point, "result": res, "n_initial": budget["n_initial"],
            "ends": ends, "singles": singles,
            "times": {"front": t_front, **{f"slsqp_{k}": v for k, v in t_single.items()}}}


def planform(wing, surface_points):
    """Leading and trailing edge (x) along the span (y), root to tip."""
    s = wing.surface_from_points(surface_points)
    i_le = wing.n_chord - 1
    return s[0, :, 1], s[i_le, :, 0], s[0, :, 0]


def plot(out, path):
    """Front and end points, hypervolume per cycle, planforms of the ends."""
    res, singles, base = out["result"], out["singles"], out["base"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8))
    ax = axes[0]
    f, ok = res.f_model, res.feasible
    ax.plot(f[ok, 0], f[ok, 1], ".", color="0.6", label=f"feasible samples ({ok.sum()})")
    ax.plot(f[~ok, 0], f[~ok, 1], "x", color="0.8", ms=4,
            label=f"infeasible samples ({(~ok).sum()})")
    order = np.argsort(res.front_mean[:, 0])
    ax.plot(res.front_mean[order, 0], res.front_mean[order, 1], "-", color="C1", lw=1,
            label="predicted front (last cycle)")
    pf = res.pareto_f
    ax.step(pf[:, 0], pf[:, 1], "o-", where="post", color="C0", ms=4,
            label=f"evaluated front ({len(pf)})")
    for name, color, marker in (("m075", "C2", "*"), ("m080", "C3", "P")):
        t = singles[name]["trimmed"]
        ax.plot(t["m075"]["CD"], t["m080"]["CD"], marker, color=color, ms=13, mec="k",
                label=f"SLSQP optimum at Mach {POINTS[name]:.2f}")
    ax.plot(base["m075"]["CD"], base["m080"]["CD"], "ks", label="baseline (reference point)")
    lo = np.min(np.r_[pf, [[singles[n]["trimmed"][m]["CD"] for m in POINTS]
                           for n in POINTS]], axis=0)
    hi = np.array([base["m075"]["CD"], base["m080"]["CD"]])
    pad = 0.08 * (hi - lo)
    ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    ax.set_ylim(lo[1] - pad[1], hi[1] + pad[1])
    ax.set_xlabel("C_D at Mach 0.75 (counts, CL = 0.5)")
    ax.set_ylabel("C_D at Mach 0.80 (counts, CL = 0.5)")
    ax.legend(fontsize=7)
    ax.set_title("Pareto front, 100 evaluations" if res.x.shape[0] >= 100 else "Pareto front")
    ax = axes[1]
    per_sample = res.best_history()
    ax.plot(np.arange(1, per_sample.size + 1), per_sample, "-", color="C0", lw=1,
            label="after each evaluation")
    hist = [h for h in res.history if "hypervolume" in h]
    ax.plot([h["n_evaluations"] for h in hist], [h["hypervolume"] for h in hist], "o",
            color="C0", label="end of each infill cycle")
    ax.axvline(out["n_initial"], color="0.6", ls=":", lw=1, label="end of the LHS")
    ax.set_xlabel("evaluations")
    ax.set_ylabel("hypervolume (counts^2, reference: the baseline)")
    ax.legend(fontsize=7)
    ax.set_title("Hypervolume of the evaluated front")
    ax = axes[2]
    wing, ev = out["wing"], out["evaluators"]["m080"]
    designs = [("baseline", np.zeros(out["param"].n_dv), "k")]
    designs += [(f"front end, least C_D at Mach {POINTS[n]:.2f}", out["ends"][n]["pilot_disp"], c)
                for n, c in (("m075", "C2"), ("m080", "C3"))]
    for label, x, color in designs:
        y, le, te = planform(wing, ev.evaluate(x, 0.0)["surface"])
        ax.plot(y, le, "-", color=color, label=label)
        ax.plot(y, te, "-", color=color)
    ax.invert_yaxis()
    ax.set_aspect("equal")
    ax.set_xlabel("y (m)")
    ax.set_ylabel("x (m)")
    ax.legend(fontsize=7)
    ax.set_title("Planforms of the front's ends")
    fig.tight_layout()
    with AtomicFile(path, suffix=".png") as tmp:  # a finished figure or none
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


def summary(out):
    """The figures printed and saved."""
    res, singles = out["result"], out["singles"]
    hist = [h for h in res.history if "hypervolume" in h]
    pf = res.pareto_f
    return {
        "evaluations": int(res.x.shape[0]), "feasible": int(res.feasible.sum()),
        "pareto_size": int(len(pf)), "hypervolume": float(res.hypervolume()),
        "hypervolume_after_lhs": float(res.best_history()[out["n_initial"] - 1]),
        "hypervolume_per_cycle": [float(h["hypervolume"]) for h in hist],
        "ref_point": [float(v) for v in out["ref_point"]],
        "baseline": {n: out["base"][n]["CD"] for n in POINTS},
        "front_ends": {"least_CD_075": pf[0].tolist(), "least_CD_080": pf[-1].tolist()},
        "front_spread": (pf.max(axis=0) - pf.min(axis=0)).tolist(),
        # the front and the two single-Mach optima together: how much the optima add
        "hypervolume_with_slsqp": float(hypervolume(np.vstack(
            [pf] + [[s["trimmed"][m]["CD"] for m in POINTS] for s in singles.values()]),
            out["ref_point"])),
        "slsqp": {n: {"CD_075": s["trimmed"]["m075"]["CD"], "CD_080": s["trimmed"]["m080"]["CD"],
                      "success": s["success"], "iterations": s["iterations"],
                      "evaluations": s["evaluations"], "gradients": s["gradients"]}
                  for n, s in singles.items()},
        "designs": {label: {"pilot_disp": np.asarray(x).tolist(), "trimmed": t}
                    for label, x, t in designs_table(out)},
        "times": out["times"],
    }


def designs_table(out):
    """(label, pilot displacements, trimmed figures at each Mach) of the designs shown."""
    zero = np.zeros(out["param"].n_dv)
    rows = [("baseline", zero, out["base"])]
    for name in POINTS:
        end = out["ends"][name]
        rows.append((f"front end, least CD at {POINTS[name]:.2f}", end["pilot_disp"],
                     end["trimmed"]))
    for name in POINTS:
        opt = out["singles"][name]
        rows.append((f"SLSQP at {POINTS[name]:.2f} alone", opt["pilot_disp"], opt["trimmed"]))
    return rows


def write_json(data, path):
    """Write atomically (:class:`~omffd.io.atomic_file.AtomicFile`)."""
    with AtomicFile(path) as tmp, open(tmp, "w") as f:
        f.write(json.dumps(data, indent=2))


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default=".", help="folder for the figure and the JSON file")
    parser.add_argument("--quick", action="store_true", help="a small budget (for the tests)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the surrogate driver")
    args = parser.parse_args()
    logging.basicConfig(format="%(message)s")       # the driver's line per cycle, on stderr
    logging.getLogger("omffd.opt").setLevel(logging.INFO)
    outdir = pathlib.Path(args.out)
    outdir.mkdir(parents=True, exist_ok=True)
    os.environ["OPENMDAO_WORKDIR"] = str(outdir / "openmdao")   # OpenMDAO's own files
    budget = BUDGETS["quick" if args.quick else "full"]
    out = run(budget, seed=args.seed)
    data = summary(out)
    plot(out, outdir / "wing_two_mach.png")
    write_json(data, outdir / "wing_two_mach.json")
    base, s = data["baseline"], data["slsqp"]
    print(f"baseline trimmed to CL = 0.5: {base['m075']:.1f} counts at Mach 0.75, "
          f"{base['m080']:.1f} at Mach 0.80 (the reference point)")
    print(f"surrogate driver: {data['evaluations']} evaluations "
          f"({budget['n_initial']} LHS + infill, batches of 4), {data['feasible']} feasible, "
          f"{data['pareto_size']} on the front, {data['times']['front']:.0f} s")
    print(f"hypervolume (counts^2): {data['hypervolume_after_lhs']:.1f} after the LHS, then per "
          f"cycle {', '.join(f'{h:.1f}' for h in data['hypervolume_per_cycle'])}")
    print("front (CD at 0.75, CD at 0.80):")
    for f075, f080 in out["result"].pareto_f:
        print(f"  {f075:7.2f} {f080:7.2f}")
    print(f"front spread: {data['front_spread'][0]:.2f} counts at 0.75, "
          f"{data['front_spread'][1]:.2f} at 0.80; hypervolume {data['hypervolume']:.1f}, "
          f"{data['hypervolume_with_slsqp']:.1f} with the two SLSQP optima added")
    for name, end in (("m075", "least_CD_075"), ("m080", "least_CD_080")):
        f = data["front_ends"][end]
        print(f"SLSQP at Mach {POINTS[name]:.2f} ({s[name]['evaluations']} evaluations + "
              f"{s[name]['gradients']} gradients, success {s[name]['success']}, "
              f"{data['times']['slsqp_' + name]:.0f} s): "
              f"({s[name]['CD_075']:.2f}, {s[name]['CD_080']:.2f}); front end "
              f"({f[0]:.2f}, {f[1]:.2f}), {f[0] - s[name]['CD_075']:+.2f} and "
              f"{f[1] - s[name]['CD_080']:+.2f} counts from it")
    print("trimmed to CL = 0.5 at each Mach (counts: total = wave + viscous + induced; "
          "area/baseline):")
    base_area = out["base"]["m075"]["area"]
    for label, _, t in designs_table(out):
        cells = "  ".join(f"M{POINTS[n]:.2f} {t[n]['CD']:6.2f} = {t[n]['CDw']:5.2f} + "
                          f"{t[n]['CDv']:6.2f} + {t[n]['CDi']:5.2f}" for n in POINTS)
        print(f"  {label:30s} {cells}  area {t['m075']['area'] / base_area:.3f}")
    print(f"wrote {outdir / 'wing_two_mach.png'} and {outdir / 'wing_two_mach.json'}")


if __name__ == "__main__":
    main()
