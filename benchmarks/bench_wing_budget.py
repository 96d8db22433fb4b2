"""Where the time of ``omffd wing`` goes: both surrogate levels of a budget, split into parts.

Runs the hierarchical wing drag minimization of ``omffd wing`` (the coarse level: 81 LHS +
80 infill evaluations, then the fine level: the 161 coarse samples mapped plus 80 infill)
with the effort of a named budget (``--budget paper``: 2 hyperparameter starts, NSGA-II 100 x
100, ``KRG`` coarse and ``KPLS`` fine; ``default``: 1 start, NSGA-II 60 x 50), the volume-only
constraint set (``--constraints paper``) and no SLSQP reference, into a temporary folder, and
prints per level the driver's wall time split into: the model evaluations (with the driver's
recording of each sample), the kriging fits, the infill searches (NSGA-II, polish, believer
batch), the Sobol analysis at the end of the level and the rest (bookkeeping: setup, the
optimizer's tell, the result). The evaluations are timed around the driver's batch
evaluation, the fits and searches are those the driver records per cycle in its history.

Usage: ``python benchmarks/bench_wing_budget.py [--budget paper default] [--seed 0]
[--constraints paper] [--json out.json]``. About 2-4 minutes per budget on one core.
"""

import os

# one BLAS thread, as ``omffd wing`` runs (set before NumPy loads)
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from omffd.cases.wing_study import WingStudy  # noqa: E402
from omffd.opt.infill_cycle import InfillCycle  # noqa: E402
from omffd.opt.surrogate_driver import SurrogateDriver  # noqa: E402

TIMES = {"driver": [], "evaluations": 0.0, "sobol": 0.0}


def _timed(cls, name, key):
    """Add the time of every call of ``cls.name`` to ``TIMES[key]``."""
    original = getattr(cls, name)

    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            dt = time.perf_counter() - t0
            if isinstance(TIMES[key], list):
                TIMES[key].append(dt)
            else:
                TIMES[key] += dt

    setattr(cls, name, wrapper)


def _level_rows(result, driver_s, eval_s, sobol_s):
    rows = []
    for label, res, wall, ev, sob in zip(("coarse", "fine"), result.levels.levels, driver_s,
                                         eval_s, sobol_s):
        hist = res.history
        fits = sum(h["fit_time"] for h in hist)
        infill = sum(h["infill_time"] for h in hist)
        rows.append({"level": label, "evaluations": int(res.n_evaluations),
                     "cycles": len(hist), "driver_s": wall, "evaluation_s": ev,
                     "fit_s": fits, "infill_s": infill, "sobol_s": sob,
                     "rest_s": wall - ev - fits - infill - sob,
                     "overhead_s": wall - ev,
                     "best_CD": float(res.f_model[res.best_index]),
                     "max_fit_cycle_s": max(h["fit_time"] for h in hist),
                     "median_infill_cycle_s": float(np.median([h["infill_time"]
                                                               for h in hist]))})
    return rows


def run(budget, seed, constraints):
    """Run one study and return its per-level rows and its total time."""
    TIMES.update(driver=[], evaluations=0.0, sobol=0.0)
    evals, sobols, t_eval, t_sob = [], [], 0.0, 0.0

    original_run = SurrogateDriver.run

    def level_run(self):
        nonlocal t_eval, t_sob
        out = original_run(self)
        evals.append(TIMES["evaluations"] - t_eval)
        sobols.append(TIMES["sobol"] - t_sob)
        t_eval, t_sob = TIMES["evaluations"], TIMES["sobol"]
        return out

    SurrogateDriver.run = level_run
    try:
        with tempfile.TemporaryDirectory() as tmp:
            study = WingStudy(os.path.join(tmp, "run"), budget, seed=seed, reference=False,
                              progress=False, constraints=constraints)
            t0 = time.perf_counter()
            result = study.run()
            total = time.perf_counter() - t0
    finally:
        SurrogateDriver.run = original_run
    return _level_rows(result, TIMES["driver"], evals, sobols), total


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--budget", nargs="+", default=["paper", "default"])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--constraints", default="paper", choices=("paper", "design"))
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    _timed(SurrogateDriver, "run", "driver")
    _timed(SurrogateDriver, "_evaluate_batch", "evaluations")
    _timed(InfillCycle, "significance", "sobol")
    out = []
    head = (f"{'budget':8} {'level':7} {'evals':>5} {'driver':>7} {'evals s':>7} "
            f"{'fits':>6} {'infill':>6} {'sobol':>6} {'rest':>6} {'overhead':>8} "
            f"{'best CD':>9}")
    lines = [head, "-" * len(head)]
    for budget in args.budget:
        load = os.getloadavg()[0]
        rows, total = run(budget, args.seed, args.constraints)
        for r in rows:
            lines.append(f"{budget:8} {r['level']:7} {r['evaluations']:5d} "
                         f"{r['driver_s']:7.1f} {r['evaluation_s']:7.1f} {r['fit_s']:6.1f} "
                         f"{r['infill_s']:6.1f} {r['sobol_s']:6.1f} {r['rest_s']:6.1f} "
                         f"{r['overhead_s']:8.1f} {r['best_CD']:9.4f}")
        both = sum(r["driver_s"] for r in rows)
        lines.append(f"{budget:8} both    {'':5} {both:7.1f}  (whole study {total:.1f} s, "
                     f"load {load:.1f} -> {os.getloadavg()[0]:.1f})")
        out.append({"budget": budget, "seed": args.seed, "levels": rows, "study_s": total,
                    "drivers_s": both, "load": [load, os.getloadavg()[0]]})
    print("\n".join(lines))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
