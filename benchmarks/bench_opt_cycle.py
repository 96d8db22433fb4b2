"""Time one surrogate cycle: kriging fits for 17 variables x 161 samples plus the infill search.

Usage: ``python benchmarks/bench_opt_cycle.py [--objectives 1] [--constraints 1]
[--model KRG|KPLS|GEK] [--constraint-mode mean|pof] [--smt-predict] [--fd-polish]
[--driver]``; prints JSON. One cycle is what the driver does
between two batches (:class:`omffd.opt.infill_cycle.InfillCycle`): fit one kriging model per
objective and per constraint, then the NSGA-II infill search, its SLSQP polish and the batch of
4 (kriging believer). Goals: one objective and one constraint <= 20 s; two objectives and two
constraints <= 30 s, on the 2-core reference machine (SMT's KRG alone: 77 s with its default
n_start=10 and threaded BLAS).

``--smt-predict`` predicts with SMT's ``predict_values``/``predict_variances`` instead of the
NumPy predictor of the fitted parameters (the behaviour before 2026-12-24), for a before/after
figure in one checkout. ``--fd-polish`` makes the infill polish take forward differences of
its criteria (the behaviour before the evening of 2026-12-24) instead of the kriging's exact
derivatives; the JSON gives the time spent in the polish (``polish_s``) and its criterion
calls apart. ``--model GEK`` gives every sample the exact derivatives of its objective and
constraint (one objective, one constraint) and fits the gradient-enhanced kriging
(``gradients``, ``gek_max_gradients=40``); ``--constraint-mode pof`` multiplies the EI by the
probability of feasibility. ``--driver`` times whole driver runs instead (a 9-variable quadratic
with one constraint, ``--n-samples`` evaluations of which 81 initial, polish from the start)
and prints the median fit, infill, evaluation and bookkeeping time per cycle, with and without
the NumPy predictor.
"""

import argparse
import json
import time
from types import SimpleNamespace

import numpy as np
import openmdao.api as om
from smt.sampling_methods import LHS

from omffd.opt import infill, infill_cycle, kriging_predictor
from omffd.opt.infill_cycle import InfillCycle
from omffd.opt.sample_set import SampleSet
from omffd.opt.surrogate_driver import SurrogateDriver


def objectives(x, n_obj):
    f1 = np.sum((x - 0.3) ** 2, axis=1) + 0.3 * np.sin(6 * x[:, 0]) * x[:, 1]
    f2 = np.sum((x - 0.7) ** 2, axis=1) + 0.2 * np.cos(5 * x[:, 2])
    f3 = np.sum(np.abs(x - 0.5), axis=1)
    return np.c_[f1, f2, f3][:, :n_obj]


def constraints(x, n_con):
    g = [0.5 - np.sum(x[:, :4], axis=1) / 4, np.sum(x[:, 4:8], axis=1) / 4 - 0.8]
    return np.array(g[:n_con]).T.reshape(len(x), n_con)


def gradients(x):
    """Derivatives (n, 1, d) of the first objective and of the first constraint."""
    df = 2.0 * (x - 0.3)
    df[:, 0] += 1.8 * np.cos(6 * x[:, 0]) * x[:, 1]
    df[:, 1] += 0.3 * np.sin(6 * x[:, 0])
    dc = np.zeros_like(x)
    dc[:, :4] = -0.25
    return df[:, None, :], dc[:, None, :]


def smt_predict(on):
    """Make the surrogates predict with SMT (`on`) or with the NumPy predictor."""
    cls = kriging_predictor.KrigingPredictor
    if not hasattr(cls, "_from_smt"):
        cls._from_smt = cls.from_smt
    cls.from_smt = (lambda model: None) if on else cls._from_smt


POLISH = {"s": 0.0, "calls": 0}


def timed_polish(fd):
    """Time the infill polish; with `fd`, forward differences instead of exact derivatives."""
    if not hasattr(infill, "_local_minimize"):
        infill._local_minimize, infill_cycle._exact = infill.local_minimize, (
            infill_cycle._derivatives)

    def local_minimize(*args, **kwargs):
        t0 = time.perf_counter()
        out = infill._local_minimize(*args, **kwargs)
        POLISH["s"] += time.perf_counter() - t0
        POLISH["calls"] += out[3]
        return out

    infill.local_minimize = local_minimize
    infill_cycle._derivatives = (lambda sur, sur_c: None) if fd else infill_cycle._exact


def driver_cycles(n_var, budget, n_start, on_smt):
    """Median per-cycle times of one driver run (seconds)."""
    smt_predict(on_smt)
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("q", om.ExecComp(["f = sum((x - 0.3)**2) + 0.3*sin(6*x[0])*x[1]",
                                               "c = 0.5 - sum(x[:4])/4"],
                                              x=np.zeros(n_var)), promotes=["*"])
    prob.model.add_design_var("x", lower=0.0, upper=1.0)
    prob.model.add_objective("f")
    prob.model.add_constraint("c", upper=0.0)
    prob.driver = SurrogateDriver(n_initial=81, max_evaluations=budget, n_start=n_start,
                                  seed=0, sobol_samples=0, progress=False, polish_after=0.0)
    prob.setup()
    t0 = time.perf_counter()
    prob.run_driver()
    total = time.perf_counter() - t0
    prob.cleanup()
    hist = prob.driver.optimization_result.history
    parts = {k: float(np.median([h[k] for h in hist]))
             for k in ("time", "fit_time", "infill_time", "evaluation_time")}
    parts["bookkeeping_time"] = float(np.median(
        [h["time"] - h["fit_time"] - h["infill_time"] - h["evaluation_time"] for h in hist]))
    return {"predict": "SMT" if on_smt else "NumPy", "cycles": len(hist), "run_s": total,
            "median_cycle_s": parts}


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--n-var", type=int, default=17)
    parser.add_argument("--n-samples", type=int, default=161)
    parser.add_argument("--objectives", type=int, default=1, choices=(1, 2, 3))
    parser.add_argument("--constraints", type=int, default=1, choices=(0, 1, 2))
    parser.add_argument("--n-start", type=int, default=2)
    parser.add_argument("--model", default="KRG", choices=("KRG", "KPLS", "GEK"))
    parser.add_argument("--constraint-mode", default="mean", choices=("mean", "pof"))
    parser.add_argument("--batch", type=int, default=4)
    parser.add_argument("--smt-predict", action="store_true")
    parser.add_argument("--driver", action="store_true")
    parser.add_argument("--fd-polish", action="store_true")
    args = parser.parse_args()
    timed_polish(args.fd_polish)
    if args.driver:
        print(json.dumps([driver_cycles(args.n_var, args.n_samples, args.n_start, on)
                          for on in (True, False)], indent=2))
        return
    smt_predict(args.smt_predict)
    d, n_obj, n_con = args.n_var, args.objectives, args.constraints
    x = LHS(xlimits=np.c_[np.zeros(d), np.ones(d)], criterion="ese", seed=0)(args.n_samples)
    f, c = objectives(x, n_obj), constraints(x, n_con)
    gek = args.model == "GEK"
    if gek and (n_obj, n_con) != (1, 1):
        parser.error("--model GEK needs --objectives 1 --constraints 1")
    df, dc = gradients(x) if gek else (None, None)
    samples = SampleSet(d, n_con, n_obj)
    for i, (xi, fi, ci) in enumerate(zip(x, f, c)):
        samples.add(xi, fi, ci, True, "evaluated", 0,
                    **({"df": df[i], "dc": dc[i]} if gek else {}))
    layout = SimpleNamespace(lower=np.zeros(d), upper=np.ones(d), n_var=d, n_obj=n_obj,
                             n_con=n_con, con_lower=np.full(n_con, -np.inf),
                             con_upper=np.zeros(n_con))
    options = SurrogateDriver(n_start=args.n_start, seed=0, batch_size=args.batch,
                              surrogate="KRG" if gek else args.model,
                              constraint_mode=args.constraint_mode,
                              **({"gradients": True, "gek_max_gradients": 40} if gek else {})
                              ).options
    ref = None
    if n_obj > 1:
        ok = np.all(c <= 0, axis=1)
        ref = f[ok].max(axis=0) + 0.1 * np.ptp(f[ok], axis=0)
    options["polish_after"] = 0.0  # the cycle of the end of a run, polish included
    cycle = InfillCycle(layout, options)
    t0 = time.perf_counter()
    front, sur = cycle.run(samples, np.random.default_rng(0), ref)
    t_cycle = time.perf_counter() - t0
    xt = np.random.default_rng(1).random((500, d))
    err = sur.predict(xt)[0] - objectives(xt, n_obj)
    print(json.dumps({
        "n_var": d, "n_samples": args.n_samples, "n_obj": n_obj, "n_con": n_con,
        "model": args.model, "n_start": args.n_start,
        "constraint_mode": args.constraint_mode,
        "predict": "SMT" if args.smt_predict else "NumPy", "fit_s": cycle.timing["fit_time"],
        "infill_s": cycle.timing["infill_time"], "cycle_s": t_cycle,
        "polish": "forward differences" if args.fd_polish else "exact derivatives",
        "polish_s": POLISH["s"], "polish_criterion_calls": POLISH["calls"],
        "batch": int(front.x.shape[0]),
        "max_criterion": front.max_ei,
        "test_rmse_over_std": (np.sqrt(np.mean(err**2, axis=0))
                               / np.std(objectives(xt, n_obj), axis=0)).tolist(),
    }, indent=2))


if __name__ == "__main__":
    main()
