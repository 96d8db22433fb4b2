"""Median hypervolume of omffd's NSGA-II and pymoo's NSGA-II at equal evaluations.

Usage: ``python benchmarks/bench_opt_nsga2.py [--seeds 5] [--generations 200]``; prints JSON.
pymoo is a test-only dependency (``pip install pymoo``).
"""

import argparse
import json
import time

import numpy as np

from omffd.opt.analytic_problems import bnh, zdt1, zdt2, zdt3
from omffd.opt.genetic_algorithm import nsga2
from omffd.opt.hypervolume_indicator import hypervolume_2d

PROBLEMS = {
    "zdt1": (zdt1, np.zeros(30), np.ones(30), [1.1, 1.1], 0),
    "zdt2": (zdt2, np.zeros(30), np.ones(30), [1.1, 1.1], 0),
    "zdt3": (zdt3, np.zeros(30), np.ones(30), [1.1, 1.1], 0),
    "bnh": (bnh, np.zeros(2), np.array([5.0, 3.0]), [140.0, 50.0], 2),
}


def pymoo_hv(name, seed, n_gen, pop):
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    fn, lo, hi, ref, n_con = PROBLEMS[name]

    class Wrapped(Problem):
        def __init__(self):
            super().__init__(n_var=len(lo), n_obj=2, n_ieq_constr=n_con, xl=lo, xu=hi)

        def _evaluate(self, x, out, *args, **kwargs):
            r = fn(x)
            if isinstance(r, tuple):
                out["F"], out["G"] = r
            else:
                out["F"] = r

    res = minimize(Wrapped(), NSGA2(pop_size=pop), ("n_gen", n_gen), seed=seed, verbose=False)
    return hypervolume_2d(res.F if res.F is not None else np.zeros((0, 2)), ref)


def omffd_hv(name, seed, n_gen, pop):
    fn, lo, hi, ref, _ = PROBLEMS[name]
    res = nsga2(fn, lo, hi, pop_size=pop, n_generations=n_gen - 1, seed=seed)
    return hypervolume_2d(res.front_f, ref)


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--generations", type=int, default=200)
    parser.add_argument("--pop", type=int, default=100)
    args = parser.parse_args()
    out = {"pop_size": args.pop, "generations": args.generations, "seeds": args.seeds,
           "problems": {}}
    for name in PROBLEMS:
        t0 = time.perf_counter()
        ours = [omffd_hv(name, s, args.generations, args.pop) for s in range(args.seeds)]
        t1 = time.perf_counter()
        theirs = [pymoo_hv(name, s, args.generations, args.pop) for s in range(args.seeds)]
        t2 = time.perf_counter()
        out["problems"][name] = {
            "median_hv_omffd": float(np.median(ours)),
            "median_hv_pymoo": float(np.median(theirs)),
            "ratio": float(np.median(ours) / np.median(theirs)),
            "time_omffd_s": (t1 - t0) / args.seeds,
            "time_pymoo_s": (t2 - t1) / args.seeds,
        }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
