"""Sections ``driver_self`` and ``driver_split``: SurrogateDriver batches on two ranks, one
Problem per rank (mpi4py only) or one Problem on both processes split into models
(procs_per_model, petsc4py).

Rank 0 reports what the recorder file holds, every rank what it evaluated and what the driver
found; a serial run of the same driver on rank 0 is the reference.
"""

import pathlib

import numpy as np
import openmdao.api as om
from openmdao.core.analysis_error import AnalysisError


class Branin(om.ExplicitComponent):
    """The Branin function with a disc constraint; raises AnalysisError on demand."""

    def initialize(self):
        self.options.declare("fail_on", default=None, allow_none=True,
                             desc="(rank, k): the k-th evaluation on that world rank raises")
        self.evaluations = 0

    def setup(self):
        self.add_input("x", np.zeros(2))
        self.add_output("f")
        self.add_output("g")
        self.declare_partials("*", "x")  # used by the driver's option gradients only

    def compute(self, inputs, outputs):
        from mpi4py import MPI

        self.evaluations += 1
        fail = self.options["fail_on"]
        if fail is not None and fail[:2] == (MPI.COMM_WORLD.Get_rank(), self.evaluations):
            error = fail[2] if len(fail) > 2 else AnalysisError
            raise error(f"solver diverged (evaluation {self.evaluations} on rank "
                        f"{MPI.COMM_WORLD.Get_rank()})")
        x1, x2 = inputs["x"]
        outputs["f"] = ((x2 - 5.1 / (4 * np.pi**2) * x1**2 + 5 / np.pi * x1 - 6) ** 2
                        + 10 * (1 - 1 / (8 * np.pi)) * np.cos(x1) + 10)
        outputs["g"] = (x1 - 2.5) ** 2 + (x2 - 7.5) ** 2

    def compute_partials(self, inputs, partials):
        x1, x2 = inputs["x"]
        h = x2 - 5.1 / (4 * np.pi**2) * x1**2 + 5 / np.pi * x1 - 6
        partials["f", "x"] = [2 * h * (-5.1 / (2 * np.pi**2) * x1 + 5 / np.pi)
                              - 10 * (1 - 1 / (8 * np.pi)) * np.sin(x1), 2 * h]
        partials["g", "x"] = [2 * (x1 - 2.5), 2 * (x2 - 7.5)]


def read_derivatives(path):
    """The recorded total derivatives of each driver case (None where a case has none)."""
    cases = om.CaseReader(str(path)).get_cases("driver", recurse=False)
    out = []
    for c in cases:
        d = c.derivatives
        out.append(None if d is None else [np.ravel(d["f", "x"]).tolist(),
                                           np.ravel(d["g", "x"]).tolist()])
    return out


def gradients(mode, world, out):
    """A batch of 8 with gradients on 2 ranks: every case recorded with its derivatives."""
    from mpi4py import MPI

    rec = out / f"{mode}_gradients.sql"
    spread = {"evaluation_comm": world} if mode == "self" else {"procs_per_model": 1}
    prob = problem(MPI.COMM_SELF if mode == "self" else world, rec, None, n_initial=8,
                   max_evaluations=8, batch_size=4, gradients=True, gradient_model="none",
                   **spread)
    res = run(prob)
    result = {"df": res.df[:, 0].tolist(), "dc": res.dc[:, 0].tolist(),
              "x": res.x_model.tolist(), "n_gradients": res.n_gradients,
              "evaluations_here": prob.model.branin.evaluations}
    world.Barrier()
    if world.Get_rank() == 0:
        result["recorded"] = read_derivatives(rec)
        result["recorded_x"] = [c["x"] for c in read_cases(rec)]
    return result


def problem(comm, recorder, fail_on=None, **driver_options):
    from omffd.opt import SurrogateDriver

    prob = om.Problem(comm=comm, reports=False)
    prob.model.add_subsystem("branin", Branin(fail_on=fail_on), promotes=["*"])
    prob.model.add_design_var("x", lower=[-5.0, 0.0], upper=[10.0, 15.0])
    prob.model.add_objective("f")
    prob.model.add_constraint("g", upper=50.0)
    prob.driver = SurrogateDriver(**{"seed": 3, "n_start": 1, "infill_pop_size": 20,
                                     "infill_generations": 10, "sobol_samples": 0,
                                     **driver_options})
    if recorder is not None:
        prob.driver.add_recorder(om.SqliteRecorder(str(recorder)))
    prob.setup()
    return prob


def run(prob):
    prob.run_driver()
    res = prob.driver.optimization_result
    return res


def read_cases(path):
    cases = om.CaseReader(str(path)).get_cases("driver", recurse=False)
    return [{"name": c.name, "x": np.ravel(c.get_design_vars(scaled=False)["x"]).tolist(),
             "success": bool(c.success), "msg": c.msg.strip().splitlines()[-1] if c.msg else ""}
            for c in cases]


def errors(mode, world, out):
    from mpi4py import MPI
    from mpi_script import error_message

    out_errors = {}
    if mode == "split":
        out_errors["ppm"] = error_message(lambda: problem(world, None, procs_per_model=3))
        out_errors["evaluation_comm"] = error_message(
            lambda: problem(world, None, evaluation_comm=world))
        bug = problem(world, None, (1, 2, RuntimeError), n_initial=4, max_evaluations=4,
                      procs_per_model=1)
    else:
        rec = out / "rank0_only.sql" if world.Get_rank() == 0 else None
        out_errors["recorder_on_rank0_only"] = error_message(lambda: run(problem(
            MPI.COMM_SELF, rec, None, n_initial=4, max_evaluations=4, evaluation_comm=world)))
        bug = problem(MPI.COMM_SELF, None, (1, 2, RuntimeError), n_initial=4,
                      max_evaluations=4, evaluation_comm=world)
    out_errors["runtime_error"] = error_message(lambda: run(bug))
    return out_errors


def section(world, out_dir, mode):
    """The driver runs of ``mode`` ("self" or "split") on this rank."""
    from mpi4py import MPI

    out = pathlib.Path(out_dir)
    rank = world.Get_rank()
    result = {"rank": rank}
    for case, budget, batch, fail_on in (("doe", 8, 4, (1, 1)), ("cycles", 16, 4, None)):
        rec = out / f"{mode}_{case}.sql"
        if mode == "self":
            prob = problem(MPI.COMM_SELF, rec, fail_on, n_initial=8, max_evaluations=budget,
                           batch_size=batch, evaluation_comm=world)
            if rank == 0 and case == "doe":  # a run on one rank only must not block it
                prob.model.branin.options["fail_on"] = None
                prob.run_model()
                prob.model.branin.evaluations = 0
                prob.model.branin.options["fail_on"] = fail_on
        else:
            prob = problem(world, rec, fail_on, n_initial=8, max_evaluations=budget,
                           batch_size=batch, procs_per_model=1)
        res = run(prob)
        best = int(np.argmin(np.where(res.success, res.f_model, np.inf)))
        result[case] = {
            "x": res.x_model.tolist(), "f": res.f_model.tolist(),
            "success": res.success.tolist(),
            "evaluations_here": prob.model.branin.evaluations,
            "final_f": float(prob.get_val("f")[0]), "best_f": float(res.f_model[best]),
            "message": res.message,
        }
        world.Barrier()
        if rank == 0:
            result[case]["recorded"] = read_cases(rec)
            result[case]["files"] = sorted(p.name for p in out.iterdir()
                                           if p.name.startswith(f"{mode}_{case}"))
            serial = run(problem(MPI.COMM_SELF, None, None, n_initial=8,
                                 max_evaluations=budget, batch_size=batch))
            result[case]["serial_x"] = serial.x_model.tolist()
            result[case]["serial_f"] = serial.f_model.tolist()
    if mode == "split":  # one model on both processes: the samples in sequence
        prob = problem(world, None, None, n_initial=6, max_evaluations=6, procs_per_model=2)
        res = run(prob)
        result["one_model"] = {"evaluations_here": prob.model.branin.evaluations,
                               "f": res.f_model.tolist()}
    # unseeded: every rank runs with rank 0's drawn seed; the option itself stays None
    spread = {"evaluation_comm": world} if mode == "self" else {"procs_per_model": 1}
    prob = problem(MPI.COMM_SELF if mode == "self" else world, None, None, n_initial=6,
                   max_evaluations=10, batch_size=2, seed=None, **spread)
    res = run(prob)
    result["unseeded"] = {"x": res.x_model.tolist(), "seed": res.seed,
                          "option": prob.driver.options["seed"]}
    result["gradients"] = gradients(mode, world, out)
    if mode == "self":
        result["hierarchical"] = hierarchical(world)
    result["errors"] = errors(mode, world, out)
    return result


def hierarchical(world):
    """Two levels of one Problem per rank, the second seeded with the first's samples."""
    from mpi4py import MPI

    from omffd.opt import HierarchicalOptimization

    counts = []

    def build(n_initial, budget):
        def make():
            prob = problem(MPI.COMM_SELF, None, None, n_initial=n_initial,
                           max_evaluations=budget, batch_size=2, evaluation_comm=world)
            counts.append(prob.model.branin)
            return prob
        return make

    res = HierarchicalOptimization([build(6, 6), (build(0, 4), lambda x: x)]).run()
    return {"n_evaluations": res.n_evaluations, "best_f": res.best_f,
            "evaluations_here": [c.evaluations for c in counts],
            "level_f": [r.f.tolist() for r in res.levels]}
