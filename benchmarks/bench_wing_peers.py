"""omffd's SurrogateDriver against egobox's Egor on the wing levels of ``omffd wing``.

The problem is the coarse level of the seed paper's wing drag minimization: 9 variables (x and
z of the kink and tip pilots in cm, the angle of attack in degrees, the bounds of
``omffd wing``), minimize CD in counts subject to ``CL >= 0.5``. Both optimizers start from an
81-point Latin hypercube and add 80 infill points (161 evaluations); the table gives, for each
seed, the best feasible CD after 100 and after 161 evaluations (feasible: ``CL >= 0.5 -
feasibility``, default 1e-4, egobox's own constraint tolerance) and the wall time, with the
time spent in the model's evaluations apart. The reference row is SLSQP with the model's
analytic total derivatives from the baseline trimmed to ``CL = 0.5``. The ``omffd`` rows
have the ``default`` wing budget's driver options, its coarse level's ``coarse_options``
(the batch schedule) included, under ``--options``; ``--json`` also writes every sample's
design (the pilot displacements in cm, the angle of attack).

``--hierarchical`` runs the rows of the whole hierarchical run instead, with the seed paper's
counts: the coarse level (81 LHS + 80 infill; without gradients with the ``default``
budget's coarse options, as ``omffd wing``) then the fine one (17 variables: the pilots at
60 % and 80 % of the semispan added; the 161 coarse samples mapped into it, not re-evaluated,
then 80 evaluations; without gradients the budget's fine options and axial design, as
``omffd wing``), with and without the model's gradients (option ``gradients``: each
evaluated sample gets its total derivatives, the mapped coarse samples their fine-space ones,
and the levels fit gradient-enhanced kriging); egobox's Egor on the flat 17-variable fine
problem with the same 241 evaluations (81 LHS + 160 iterations); SLSQP with the analytic totals
on the fine problem from the trimmed baseline. In CFD an adjoint (a gradient) costs about one
flow solve: the table gives the best feasible CD both per function evaluation (after 241) and
per cost in function + gradient evaluations (after a cost of 241, and at the end).

The rows give the best feasible CD per function evaluation and, where the driver computes
gradients, per function + gradient cost; ``--options`` (a JSON dict of driver options, e.g.
``'{"gradients": true, "gek_max_gradients": 40, "gradient_polish": 0.25}'``) sets the
driver of the ``omffd`` rows, and with ``--hierarchical`` both levels of the ``omffd`` and
``omffd-gradients`` rows (``--fine-options`` the fine level's on top of the budget's
``fine_options``); ``--label`` names those rows. With ``--hierarchical``,
``--new-direction-step`` sets the step of the axial design the fine level starts with along
its new directions (``HierarchicalOptimization``'s option; default the budget's, 0.1, in the
rows without gradients; 0: none), and
``--coarse-cache DIR`` keeps each seed's coarse result (a pickle per seed and coarse options)
and reads it back instead of running the coarse level again, so that fine-level variants
start from the same 161 samples (the row's wall time is then the fine level's).

Usage: ``python benchmarks/bench_wing_peers.py [--seeds 0 1 2] [--budget 161] [--options
JSON] [--label TEXT] [--hierarchical [--methods ...] [--gek-max-gradients 40]
[--fine-options JSON] [--new-direction-step 0.1 [--new-direction-sides 2]]
[--coarse-cache DIR]] [--verbose] [--json out.json]``.
egobox is a benchmark-only dependency (the ``dev`` extra). The coarse rows take about 2 x 1-2
min per seed on two cores, the hierarchical rows 13-25 min each at a load of 16-20 (the
gradient-enhanced fits; the uncapped GEK of the fine level far longer).
"""

import argparse
import contextlib
import hashlib
import io
import json
import logging
import os
import pathlib
import pickle
import time

import numpy as np
import openmdao.api as om

import omffd
from omffd.aero.wing_geometry import WingGeometry
from omffd.aero.wing_model import WingModel
from omffd.aero.wing_parameterization import ALPHA_BOUNDS, WingParameterization
from omffd.cases.wing_budget import WingBudget
from omffd.cases.wing_evaluator import WingEvaluator
from omffd.cases.wing_study import FINE_STATIONS
from omffd.opt.hierarchical import HierarchicalOptimization
from omffd.opt.surrogate_driver import SurrogateDriver

CL_MIN, PILOT_REF = 0.5, 0.01
N_DOE = 81


def _problem(par, driver=None, cd_ref=1.0, setup=True):
    prob = om.Problem(WingModel(parameterization=par), reports=False)
    prob.model.add_design_var("pilot_disp", lower=par.lower, upper=par.upper, ref=PILOT_REF)
    prob.model.add_design_var("alpha", lower=ALPHA_BOUNDS[0], upper=ALPHA_BOUNDS[1])
    prob.model.add_objective("CD_counts", ref=cd_ref)
    prob.model.add_constraint("CL", lower=CL_MIN)
    if driver is not None:
        prob.driver = driver
    if setup:
        prob.setup()
        prob.final_setup()
    return prob


def _bests(cd, cl, tol, at):
    """Best feasible CD among the first n samples, for each n of `at`."""
    feas = cl >= CL_MIN - tol
    vals = np.where(feas, cd, np.inf)
    return [float(np.min(vals[:n])) if n <= len(vals) else float("nan") for n in at]


def run_omffd(par, seed, budget, options):
    """One SurrogateDriver run; return CD, CL per sample and the times."""
    b = WingBudget.named("default")
    opts = dict(n_initial=N_DOE, max_evaluations=budget, batch_size=b.batch_size,
                n_start=b.n_start, infill_pop_size=b.infill_pop_size,
                infill_generations=b.infill_generations, sobol_samples=0, seed=seed,
                progress=False, **b.coarse_options)
    opts.update(options)
    prob = _problem(par, SurrogateDriver(**opts))
    t0 = time.perf_counter()
    prob.run_driver()
    wall = time.perf_counter() - t0
    res = prob.driver.optimization_result
    n_runs = int(prob.model.iter_count)
    prob.cleanup()
    hist = res.history
    cd = np.where(res.success, res.f_model, np.nan)
    grads = np.isfinite(res.df).any(axis=(1, 2))
    polish = {h["cycle"] for h in hist if h.get("phase") == "polish"}
    return {"cd": cd, "cl": res.c_model[:, 0], "wall": wall, "n_runs": n_runs,
            "gradient": grads, "n_gradients": int(res.n_gradients),
            "n_polish": int(np.isin(res.cycle, list(polish)).sum()),
            "evaluation": _first_design_time(hist, wall) + sum(h["evaluation_time"]
                                                               for h in hist),
            "fit": sum(h.get("fit_time", 0.0) for h in hist),
            "infill": sum(h.get("infill_time", 0.0) for h in hist),
            "x_best": res.x_model[res.best_index] if res.best_index is not None else None,
            "x": np.c_[res.x_model[:, :-1] / PILOT_REF, res.x_model[:, -1:]]}


def _first_design_time(history, wall):
    """Time of the initial design: the wall time not spent in the cycles."""
    return max(wall - sum(h["time"] for h in history), 0.0)


def run_egobox(par, seed, budget):
    """One egobox Egor run (n_doe 81, one constraint c = 0.5 - CL <= 0)."""
    import egobox as egx

    prob = _problem(par)
    spent = {"eval": 0.0, "n": 0}

    def fun(x):
        out = np.empty((x.shape[0], 2))
        for i, xi in enumerate(np.atleast_2d(x)):
            t = time.perf_counter()
            prob.set_val("pilot_disp", xi[:-1] * PILOT_REF)
            prob.set_val("alpha", xi[-1])
            prob.run_model()
            spent["eval"] += time.perf_counter() - t
            spent["n"] += 1
            out[i] = prob.get_val("CD_counts")[0], CL_MIN - prob.get_val("CL")[0]
        return out

    xlimits = np.r_[np.c_[par.lower, par.upper] / PILOT_REF, [ALPHA_BOUNDS]]
    t0 = time.perf_counter()
    egor = egx.Egor(xlimits.tolist(), n_cstr=1, n_doe=N_DOE, seed=seed)
    res = egor.minimize(fun, max_iters=budget - N_DOE).result
    wall = time.perf_counter() - t0
    y = np.asarray(res.y_doe)
    return {"cd": y[:, 0], "cl": CL_MIN - y[:, 1], "wall": wall, "evaluation": spent["eval"],
            "n_runs": spent["n"], "x": np.asarray(res.x_doe)}


def _driver_options(seed, budget_name="default"):
    b = WingBudget.named(budget_name)
    return dict(batch_size=b.batch_size, n_start=b.n_start, infill_pop_size=b.infill_pop_size,
                infill_generations=b.infill_generations, sobol_samples=0, seed=seed,
                progress=False)


def _bests_at_cost(run, tol, at):
    """Best feasible CD once a cost (function + gradient evaluations) of each `at` is spent."""
    grads = run.get("gradient", np.zeros(len(run["cd"]), bool))
    cost = np.cumsum(1 + np.asarray(grads, dtype=int))
    vals = np.where(run["cl"] >= CL_MIN - tol, run["cd"], np.inf)
    return [float(np.min(vals[cost <= c])) if np.any(cost <= c) else float("inf") for c in at]


def _memoized(func):
    last = {}

    def wrapper(x):
        key = np.ascontiguousarray(x, dtype=float).tobytes()
        if last.get("key") != key:
            last["key"], last["value"] = key, func(x)
        return np.array(last["value"])

    return wrapper


def _costs(res, prior_gradients=0):
    """Cumulative function + gradient cost after each sample of a level's evaluated samples."""
    ev = res.source != "prior"
    grads = np.isfinite(res.df[ev]).any(axis=(1, 2)) if res.df is not None else np.zeros(
        int(ev.sum()), bool)
    return prior_gradients + np.cumsum(1 + grads.astype(int))


def _cached_coarse(cache, seed, options):
    """Path of the kept coarse result of a seed, the coarse level's options and the code.

    The key holds a digest of omffd's source files, so that a result of other code is not
    read back (None without `cache`).
    """
    if cache is None:
        return None
    os.makedirs(cache, exist_ok=True)
    digest = hashlib.sha256(json.dumps(options, sort_keys=True, default=str).encode())
    package = pathlib.Path(omffd.__file__).parent
    for path in sorted(package.rglob("*.py")):
        digest.update(path.read_bytes())
    key = digest.hexdigest()
    return os.path.join(cache, f"coarse_seed{seed}_{key[:12]}.pkl")


def run_hierarchical(coarse, seed, gradients, n_fine=80, gek_max_gradients=None, options=None,
                     fine_options=None, new_direction_step=None, new_direction_sides=2,
                     coarse_cache=None):
    """The coarse and the fine level (81 + 80, then 80), with or without gradients.

    Without gradients both levels have the ``default`` budget's options, as ``omffd wing``
    (its ``coarse_options``, ``fine_options`` and ``new_direction_step``). `options` are
    further driver options of both levels (e.g. ``gradient_polish``), `fine_options` those of
    the fine level on top of them; `new_direction_step` (None: the budget's without
    gradients, none with them; 0: none) and `new_direction_sides` those of
    :class:`HierarchicalOptimization`. With `coarse_cache` (a directory) the coarse level's
    result is kept there (a pickle per seed and coarse options) and read back instead of
    running the coarse level again: the coarse level is the same for every fine-level variant.
    """
    fine0, fine_map = coarse.refine(FINE_STATIONS)
    mapping = _memoized(fine_map)
    budget = WingBudget.named("default")
    common = {**_driver_options(seed), "gradients": gradients,
              "gek_max_gradients": gek_max_gradients}
    fine_common = {**common, **({} if gradients else budget.fine_options), **(options or {}),
                   **(fine_options or {})}
    if new_direction_step is None:
        new_direction_step = None if gradients else budget.new_direction_step
    new_direction_step = new_direction_step or None
    # the coarse level as omffd wing runs it: the budget's coarse options without gradients
    common.update({} if gradients else budget.coarse_options)
    common.update(options or {})
    fine_surrogate = budget.fine_surrogate

    def build_coarse():
        return _problem(coarse, SurrogateDriver(n_initial=N_DOE, max_evaluations=2 * N_DOE - 1,
                                                **common), setup=False)

    def refine(coarse_res):
        fine, _ = fine0.hold(mapping(coarse_res.x_model)[:, :fine0.n_dv])

        def build_fine():
            return _problem(fine, SurrogateDriver(n_initial=0, max_evaluations=n_fine,
                                                  **{"surrogate": fine_surrogate,
                                                     **fine_common}), setup=False)

        return build_fine, mapping

    path = _cached_coarse(coarse_cache, seed, common)
    given = ()
    if path is not None and os.path.exists(path):
        with open(path, "rb") as f:
            given = (pickle.load(f),)
    t0 = time.perf_counter()
    res = HierarchicalOptimization([build_coarse, refine], new_direction_step=new_direction_step,
                                   new_direction_sides=new_direction_sides).run(given)
    wall = time.perf_counter() - t0
    if path is not None and not given:
        with open(path, "wb") as f:
            pickle.dump(res.levels[0], f)
    lc, lf = res.levels
    feas_c = lc.success & (lc.c_model[:, 0] >= CL_MIN - 1e-6)
    feas_f = lf.success & (lf.c_model[:, 0] >= CL_MIN - 1e-6)
    ev = lf.source != "prior"
    cd = np.r_[np.where(feas_c, lc.f_model, np.inf), np.where(feas_f, lf.f_model, np.inf)[ev]]
    n_prior_g = lf.n_gradients - int(np.isfinite(lf.df[ev]).any(axis=(1, 2)).sum())
    cost = np.r_[_costs(lc), _costs(lf, n_prior_g)[:] + _costs(lc)[-1]]
    best = np.minimum.accumulate(cd)
    hist = lc.history + lf.history
    n_polish = [sum(h.get("phase") == "polish" for h in lv.history) for lv in (lc, lf)]
    return {"n_polish": n_polish, "load": os.getloadavg()[0],
            "best_coarse": float(best[lc.n_evaluations - 1]), "best": float(best[-1]),
            "best_at_cost": {int(c): float(best[cost <= c].min()) if np.any(cost <= c)
                             else float("inf") for c in (241, int(cost[-1]))},
            "n_evaluations": res.n_evaluations, "n_gradients": res.n_gradients,
            "cost": int(cost[-1]), "wall": wall, "wall_coarse": sum(h["time"] for h in
                                                                   lc.history),
            "fit": sum(h.get("fit_time", 0.0) for h in hist),
            "infill": sum(h.get("infill_time", 0.0) for h in hist),
            "fit_fine_per_cycle": [round(h.get("fit_time", 0.0), 2) for h in lf.history],
            "fine_cycle_times": [round(h["time"], 1) for h in lf.history]}


def run_slsqp(par):
    """SLSQP with the analytic totals from the trimmed baseline."""
    alpha0 = WingEvaluator(par).trim(np.zeros(par.n_dv), CL_MIN)
    prob = om.Problem(WingModel(parameterization=par), reports=False)
    prob.model.add_design_var("pilot_disp", lower=par.lower, upper=par.upper, ref=PILOT_REF)
    prob.model.add_design_var("alpha", lower=ALPHA_BOUNDS[0], upper=ALPHA_BOUNDS[1])
    prob.model.add_objective("CD_counts", ref=100.0)
    prob.model.add_constraint("CL", lower=CL_MIN)
    prob.driver = om.ScipyOptimizeDriver(optimizer="SLSQP", tol=1e-9, maxiter=200, disp=False)
    prob.setup()
    prob.set_val("alpha", alpha0)
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        prob.run_driver()
    wall = time.perf_counter() - t0
    r = prob.driver.result
    return {"cd": float(prob.get_val("CD_counts")[0]), "cl": float(prob.get_val("CL")[0]),
            "wall": wall, "n_runs": int(r.model_evals), "n_gradients": int(r.deriv_evals)}


def _parser():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--budget", type=int, default=161)
    parser.add_argument("--feasibility", type=float, default=1e-4)
    parser.add_argument("--peers", nargs="+", default=["omffd", "egobox", "slsqp"],
                        choices=["omffd", "omffd-ga", "egobox", "slsqp"])
    parser.add_argument("--options", default="{}",
                        help="JSON dict of SurrogateDriver options for the 'omffd' rows (and, "
                             "with --hierarchical, of both levels' drivers of the 'omffd' and "
                             "'omffd-gradients' rows)")
    parser.add_argument("--fine-options", default="{}",
                        help="with --hierarchical: JSON dict of the fine level's driver options "
                             "on top of --options")
    parser.add_argument("--label", default=None, help="name of the 'omffd' rows in the table")
    parser.add_argument("--json", default=None)
    parser.add_argument("--gek-max-gradients", type=int, default=None,
                        help="the driver's option gek_max_gradients for 'omffd-gradients'")
    parser.add_argument("--verbose", action="store_true",
                        help="log every infill cycle (the best so far, the cycle's times)")
    parser.add_argument("--hierarchical", action="store_true",
                        help="the hierarchical rows (81 + 80, then 80) instead of the coarse")
    parser.add_argument("--new-direction-step", type=float, default=None,
                        help="with --hierarchical: HierarchicalOptimization's "
                             "new_direction_step (an axial design along the fine level's new "
                             "directions, this fraction of each range from the best mapped "
                             "sample); default the budget's (0.1) without gradients, none "
                             "with them; 0: none")
    parser.add_argument("--new-direction-sides", type=int, default=2, choices=[1, 2])
    parser.add_argument("--coarse-cache", default=None,
                        help="with --hierarchical: a directory keeping each seed's coarse "
                             "result (per coarse options), read back instead of running the "
                             "coarse level again (its wall time is then not in the row's)")
    parser.add_argument("--methods", nargs="+", default=["omffd", "omffd-gradients", "egobox",
                                                          "slsqp"],
                        choices=["omffd", "omffd-gradients", "egobox", "slsqp"],
                        help="the rows of --hierarchical")
    return parser


def main():
    args = _parser().parse_args()
    logging.getLogger("omffd").setLevel(logging.WARNING)
    if args.verbose:
        logging.basicConfig(format="%(asctime)s %(message)s")
        logging.getLogger("omffd.opt").setLevel(logging.INFO)
    par = WingParameterization.coarse(WingGeometry.dlr_f4())
    if args.hierarchical:
        return main_hierarchical(par, args)
    return main_coarse(par, args)


def main_coarse(par, args):
    """Run and print the coarse rows."""
    at = [100, args.budget]
    load0 = os.getloadavg()
    rows, out = [], {"load_average_start": load0, "budget": args.budget, "runs": []}
    ref = run_slsqp(par) if "slsqp" in args.peers else None
    variants = {"omffd": json.loads(args.options),
                "omffd-ga": {"infill_polish": 0, "warm_start": False, "theta_growth": 0.0}}
    for seed in args.seeds:
        for name in args.peers:
            if name == "slsqp":
                continue
            run = (run_egobox(par, seed, args.budget) if name == "egobox"
                   else run_omffd(par, seed, args.budget, variants[name]))
            load = os.getloadavg()[0]
            label = args.label if name == "omffd" and args.label else name
            best = _bests(run["cd"], run["cl"], args.feasibility, at)
            strict = _bests(run["cd"], run["cl"], 1e-6, at)
            at_cost = _bests_at_cost(run, 1e-6, at)
            n_g = run.get("n_gradients", 0)
            rows.append((label, seed, best, run["wall"], run["evaluation"], strict, at_cost,
                         n_g, load))
            out["runs"].append({"method": label, "seed": seed, "best": best, "wall": run["wall"],
                                "best_strict": strict, "evaluation": run["evaluation"],
                                "best_at_cost": at_cost, "n_gradients": n_g, "load": load,
                                "n": int(len(run["cd"])), "cd": run["cd"].tolist(),
                                "cl": run["cl"].tolist(),
                                "x": np.asarray(run["x"]).tolist(),
                                **{k: run[k] for k in ("fit", "infill", "n_runs", "n_polish")
                                   if k in run}})
            print(f"{label:9s} seed {seed}: best {best[0]:.3f} / {best[1]:.3f} "
                  f"(CL >= 0.5 - 1e-6: {strict[0]:.3f} / {strict[1]:.3f}; at a cost of "
                  f"{at[0]} / {at[1]}: {at_cost[0]:.3f} / {at_cost[1]:.3f}), "
                  f"{run['wall']:.0f} s ({run['evaluation']:.0f} s evaluating, "
                  f"{len(run['cd'])} samples + {n_g} gradients, {run['n_runs']} model runs, "
                  f"{run.get('n_polish', 0)} polish samples; load {load:.1f})", flush=True)
    _print_coarse(rows, out, at, load0, ref, args)


def _print_coarse(rows, out, at, load0, ref, args):
    """Print the coarse table and write the JSON."""
    out["load_average_end"] = os.getloadavg()
    print(f"\nload average at start {load0[0]:.1f}, at end {out['load_average_end'][0]:.1f}")
    print(f"| method | seed | best feasible CD after {at[0]} / {at[1]} evaluations, CL >= 0.5 - "
          f"{args.feasibility:g} | the same, CL >= 0.5 - 1e-6 | the same at a function + "
          f"gradient cost of {at[0]} / {at[1]} | gradients | wall time (evaluations) | load |")
    print("|---|---|---|---|---|---|---|---|")
    for name, seed, best, wall, ev, strict, cost, n_g, load in rows:
        print(f"| {name} | {seed} | {best[0]:.3f} / {best[1]:.3f} | {strict[0]:.3f} / "
              f"{strict[1]:.3f} | {cost[0]:.3f} / {cost[1]:.3f} | {n_g} | {wall:.0f} s "
              f"({ev:.0f} s) | {load:.1f} |")
    for name in dict.fromkeys(r[0] for r in rows):
        mine = [r for r in rows if r[0] == name]
        med = np.median([r[2] for r in mine], axis=0)
        med_s = np.median([r[5] for r in mine], axis=0)
        med_c = np.median([r[6] for r in mine], axis=0)
        wall = np.median([r[3] for r in mine])
        ev = np.median([r[4] for r in mine])
        print(f"| {name} | median | {med[0]:.3f} / {med[1]:.3f} | {med_s[0]:.3f} / "
              f"{med_s[1]:.3f} | {med_c[0]:.3f} / {med_c[1]:.3f} | - | {wall:.0f} s "
              f"({ev:.0f} s) | - |")
    if ref is not None:
        out["slsqp"] = ref
        print(f"| SLSQP, analytic totals, from the trimmed baseline | - | {ref['cd']:.3f} "
              f"(CL {ref['cl']:.6f}) after {ref['n_runs']} evaluations + {ref['n_gradients']} "
              f"gradients | {ref['wall']:.0f} s |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)




def main_hierarchical(par, args):
    """Run and print the hierarchical rows."""
    fine0, _ = par.refine(FINE_STATIONS)
    load0 = os.getloadavg()
    out = {"load_average_start": load0, "runs": [], "gek_max_gradients": args.gek_max_gradients}
    ref = run_slsqp(fine0) if "slsqp" in args.methods else None
    if ref is not None:
        out["slsqp"] = ref
        print(f"SLSQP fine: {ref['cd']:.3f} (CL {ref['cl']:.6f}), {ref['n_runs']} evaluations "
              f"+ {ref['n_gradients']} gradients, {ref['wall']:.0f} s", flush=True)

    def gap(cd):
        return 100.0 * (cd / ref["cd"] - 1.0) if ref is not None else float("nan")

    rows = []
    for seed in args.seeds:
        for name in args.methods:
            if name == "slsqp":
                continue
            if name == "egobox":
                run = run_egobox(fine0, seed, 3 * N_DOE - 2)
                cd = np.where(run["cl"] >= CL_MIN - 1e-6, run["cd"], np.inf)
                run = {"best": float(cd.min()), "best_coarse": float("nan"),
                       "best_at_cost": {241: float(cd.min())}, "n_evaluations": len(cd),
                       "n_gradients": 0, "cost": len(cd), "wall": run["wall"],
                       "evaluation": run["evaluation"]}
            else:
                run = run_hierarchical(par, seed, name == "omffd-gradients",
                                       gek_max_gradients=args.gek_max_gradients,
                                       options=json.loads(args.options),
                                       fine_options=json.loads(args.fine_options),
                                       new_direction_step=args.new_direction_step,
                                       new_direction_sides=args.new_direction_sides,
                                       coarse_cache=args.coarse_cache)
            if args.label and name in ("omffd", "omffd-gradients"):
                name = args.label
            run.update(method=name, seed=seed)
            out["runs"].append(run)
            rows.append(run)
            print(f"{name} seed {seed}: {json.dumps(run)}", flush=True)
    out["load_average_end"] = os.getloadavg()
    print(f"\nload average at start {load0[0]:.1f}, at end {out['load_average_end'][0]:.1f}")
    print("| method | seed | coarse best (161) | fine best (241 evaluations) | above SLSQP | "
          "evaluations + gradients = cost | best at cost 241 | polish samples (coarse, fine) "
          "| wall time | load |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['method']} | {r['seed']} | {r['best_coarse']:.3f} | {r['best']:.3f} | "
              f"{gap(r['best']):.3f} % | {r['n_evaluations']} + {r['n_gradients']} = "
              f"{r['cost']} | {r['best_at_cost'][241]:.3f} | {r.get('n_polish', '-')} | "
              f"{r['wall']:.0f} s | {r.get('load', float('nan')):.1f} |")
    if ref is not None:
        print(f"| SLSQP, analytic totals, from the trimmed baseline | - | - | {ref['cd']:.3f} | "
              f"0 | {ref['n_runs']} + {ref['n_gradients']} = "
              f"{ref['n_runs'] + ref['n_gradients']} | - | {ref['wall']:.0f} s |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
