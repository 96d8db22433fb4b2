"""Where the time of ``omffd wing`` goes: both surrogate levels of a budget, split into parts.

Runs the hierarchical wing drag minimization of ``omffd wing`` (the coarse level: 81 LHS +
80 infill evaluations, then the fine level: the 161 coarse samples mapped plus 80 infill)
with the effort of a named budget (``--budget paper``: 2 hyperparameter starts, NSGA-II 100 x
100, ``KRG`` coarse and ``KPLS`` fine; ``default``: 1 start, NSGA-II 60 x 50), the volume-only
constraint set (``--constraints paper``) and no SLSQP reference, into a temporary folder, and
prints per level the driver's time, wall and CPU (the process's own, less sensitive to the
load of a shared machine), split into: the model evaluations (with the driver's recording of
each sample), the kriging fits, the infill searches (NSGA-II, polish, believer batch), the
Sobol analysis at the end of the level and the rest (bookkeeping: setup, the optimizer's
tell, the result); "overhead" is the driver's time less the evaluations.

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

from omffd.cases.wing_study import WingStudy  # noqa: E402
from omffd.opt.infill_cycle import InfillCycle  # noqa: E402
from omffd.opt.surrogate_driver import SurrogateDriver  # noqa: E402

#: Wall and CPU seconds of the timed methods, per level (a list entry per driver run).
PARTS = ("driver", "evaluations", "fits", "infill", "sobol")
TIMES = []


def _timed(cls, name, key):
    """Add the wall and CPU time of every call of ``cls.name`` to the current level's `key`."""
    original = getattr(cls, name)

    def wrapper(*args, **kwargs):
        if key == "driver":
            TIMES.append({k: [0.0, 0.0] for k in PARTS})
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            return original(*args, **kwargs)
        finally:
            TIMES[-1][key][0] += time.perf_counter() - t0
            TIMES[-1][key][1] += time.process_time() - c0

    setattr(cls, name, wrapper)


def run(budget, seed, constraints):
    """Run one study; return its per-level rows and its wall and CPU time."""
    TIMES.clear()
    with tempfile.TemporaryDirectory() as tmp:
        study = WingStudy(os.path.join(tmp, "run"), budget, seed=seed, reference=False,
                          progress=False, constraints=constraints)
        t0, c0 = time.perf_counter(), time.process_time()
        result = study.run()
        total = (time.perf_counter() - t0, time.process_time() - c0)
    rows = []
    for label, res, times in zip(("coarse", "fine"), result.levels.levels, TIMES):
        row = {"level": label, "evaluations": int(res.n_evaluations),
               "cycles": len(res.history), "best_CD": float(res.f_model[res.best_index])}
        for j, clock in enumerate(("wall", "cpu")):
            t = {k: v[j] for k, v in times.items()}
            t["rest"] = t["driver"] - sum(t[k] for k in PARTS[1:])
            t["overhead"] = t["driver"] - t["evaluations"]
            row[clock] = t
        rows.append(row)
    return rows, total


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--budget", nargs="+", default=["paper", "default"])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--constraints", default="paper", choices=("paper", "design"))
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    _timed(SurrogateDriver, "run", "driver")
    _timed(SurrogateDriver, "_evaluate_batch", "evaluations")
    _timed(InfillCycle, "_fit", "fits")
    _timed(InfillCycle, "_search", "infill")
    _timed(InfillCycle, "significance", "sobol")
    out = []
    cols = ("driver", "evaluations", "fits", "infill", "sobol", "rest", "overhead")
    head = (f"{'budget':8} {'level':7} {'clock':5} {'evals':>5} "
            + " ".join(f"{c[:8]:>8}" for c in cols) + f" {'best CD':>9}")
    lines = [head, "-" * len(head)]
    for budget in args.budget:
        load = os.getloadavg()[0]
        rows, total = run(budget, args.seed, args.constraints)
        for r in rows:
            for clock in ("wall", "cpu"):
                lines.append(f"{budget:8} {r['level']:7} {clock:5} {r['evaluations']:5d} "
                             + " ".join(f"{r[clock][c]:8.1f}" for c in cols)
                             + f" {r['best_CD']:9.4f}")
        both = [sum(r[c]["driver"] for r in rows) for c in ("wall", "cpu")]
        lines.append(f"{budget:8} both levels: {both[0]:.1f} s wall, {both[1]:.1f} s CPU; "
                     f"whole study {total[0]:.1f} s wall, {total[1]:.1f} s CPU; load "
                     f"{load:.1f} -> {os.getloadavg()[0]:.1f}")
        out.append({"budget": budget, "seed": args.seed, "levels": rows,
                    "study_s": total, "drivers_s": both,
                    "load": [load, os.getloadavg()[0]]})
    print("\n".join(lines))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
