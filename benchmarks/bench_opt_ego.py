"""SurrogateDriver against SMT's EGO (criterion EI) at equal initial design and budget.

Usage: ``python benchmarks/bench_opt_ego.py [--seeds 5] [--driver-only]``; prints JSON with
the best value found per seed and the medians. Problems: Branin with the constraint of
:func:`omffd.opt.analytic_problems.branin_constraint` (SMT's EGO has no constraints: it gets
the exterior penalty ``f + 1000 max(g, 0)`` and its best *feasible* sample is reported), and
the unconstrained 6-D Hartmann function.
"""

import argparse
import json
import sys
import time
import warnings

import numpy as np
import openmdao.api as om
from smt.applications import EGO
from smt.design_space import DesignSpace
from smt.sampling_methods import LHS
from smt.surrogate_models import KRG

from omffd.opt.analytic_comp import AnalyticComp
from omffd.opt.analytic_problems import branin, branin_constraint, hartmann6
from omffd.opt.surrogate_driver import SurrogateDriver

PROBLEMS = {
    # name: func, constraint, lower, upper, n_doe, budget, batch_size
    "branin_constrained": (branin, branin_constraint, [-5.0, 0.0], [10.0, 15.0], 10, 30, 1),
    "hartmann6": (hartmann6, None, [0.0] * 6, [1.0] * 6, 30, 60, 2),
}


def run_driver(name, xdoe, seed, **options):
    func, con, lo, hi, _, budget, batch = PROBLEMS[name]
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("a", AnalyticComp(func=func, constraint=con, n_var=len(lo)),
                             promotes=["*"])
    prob.model.add_design_var("x", lower=lo, upper=hi)
    prob.model.add_objective("f")
    if con is not None:
        prob.model.add_constraint("g", upper=0.0)
    opts = dict(initial_cases=[{"x": x} for x in xdoe], max_evaluations=budget,
                batch_size=batch, seed=seed, sobol_samples=0, infill_generations=60,
                progress=False)
    opts.update(options)
    prob.driver = SurrogateDriver(**opts)
    prob.setup()
    prob.run_driver()
    prob.cleanup()
    res = prob.driver.optimization_result
    return res.best_f, res.n_evaluations


def run_ego(name, xdoe, seed, n_start=10):
    func, con, lo, hi, _, budget, _ = PROBLEMS[name]
    if con is None:
        def fun(x):
            return func(x)[:, None]
    else:
        def fun(x):
            return (func(x) + 1e3 * np.maximum(con(x), 0.0))[:, None]
    ego = EGO(n_iter=budget - len(xdoe), criterion="EI", xdoe=xdoe, seed=seed,
              surrogate=KRG(print_global=False, n_start=n_start,
                            design_space=DesignSpace(np.c_[lo, hi])))
    _, _, _, x_hist, _ = ego.optimize(fun=fun)
    vals = func(x_hist)
    if con is not None:
        vals = np.where(con(x_hist) <= 1e-6, vals, np.inf)
    return float(np.min(vals))


def compare(name, seeds, ego_n_start=10, with_ego=True, **options):
    _, _, lo, hi, n_doe, budget, _ = PROBLEMS[name]
    ours, theirs, used, t_ours, t_theirs = [], [], [], 0.0, 0.0
    for seed in seeds:
        xdoe = LHS(xlimits=np.c_[lo, hi], criterion="ese", seed=seed)(n_doe)
        t0 = time.perf_counter()
        best, n_used = run_driver(name, xdoe, seed, **options)
        ours.append(best)
        used.append(n_used)
        t1 = time.perf_counter()
        theirs.append(run_ego(name, xdoe, seed, ego_n_start) if with_ego else np.nan)
        t_ours += t1 - t0
        t_theirs += time.perf_counter() - t1
        print(f"{name} seed {seed}: driver {ours[-1]:.6g} ({t1 - t0:.1f} s), "
              f"EGO {theirs[-1]:.6g} ({time.perf_counter() - t1:.1f} s)", file=sys.stderr,
              flush=True)
    return {"n_doe": n_doe, "budget": budget, "driver": ours, "ego": theirs,
            "driver_evaluations": used,
            "median_driver": float(np.median(ours)), "median_ego": float(np.median(theirs)),
            "time_driver_s": t_ours / len(seeds), "time_ego_s": t_theirs / len(seeds)}


def main():
    warnings.filterwarnings("ignore", module="openmdao")
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--problem", choices=sorted(PROBLEMS), action="append",
                        help="problem(s) to run (default: all)")
    parser.add_argument("--ego-n-start", type=int, default=10,
                        help="n_start of EGO's KRG (SMT's default: 10)")
    parser.add_argument("--driver-only", action="store_true", help="skip SMT's EGO")
    parser.add_argument("--batch-method", default=None,
                        help="the driver's batch_method option (default: the driver's)")
    args = parser.parse_args()
    names = args.problem or list(PROBLEMS)
    options = {} if args.batch_method is None else {"batch_method": args.batch_method}
    out = {name: compare(name, range(args.seeds), args.ego_n_start, not args.driver_only,
                         **options) for name in names}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
