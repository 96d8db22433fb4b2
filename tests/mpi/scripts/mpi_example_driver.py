"""A surrogate-driver batch spread over the ranks: ``mpiexec -n 4 python
mpi_example_driver.py``.

mpi4py only: every rank runs its own OpenMDAO Problem on ``COMM_SELF`` and the driver spreads
each batch (the initial design, then ``batch_size`` infill points per cycle) over
``evaluation_comm``; rank 0 records every case, once, in order. With petsc4py, a Problem on
all the ranks with ``procs_per_model=k`` splits them into models of k processes instead.
"""

import openmdao.api as om
from mpi4py import MPI

from omffd.opt import SurrogateDriver


def main(world, recorder="cases.sql"):
    prob = om.Problem(comm=MPI.COMM_SELF, reports=False)  # each rank its own model
    prob.model.add_subsystem("f", om.ExecComp("f = (x - 0.3)**2 + (y + 0.2)**2"),
                             promotes=["*"])
    prob.model.add_design_var("x", lower=-1.0, upper=1.0)
    prob.model.add_design_var("y", lower=-1.0, upper=1.0)
    prob.model.add_objective("f")
    prob.driver = SurrogateDriver(n_initial=8, batch_size=4, max_evaluations=16, seed=0,
                                  evaluation_comm=world)
    prob.driver.add_recorder(om.SqliteRecorder(recorder))  # on every rank; rank 0 writes
    prob.setup()
    prob.run_driver()
    res = prob.driver.optimization_result
    return {"rank": world.Get_rank(), "n_evaluations": res.n_evaluations,
            "best_f": float(res.best_f), "x": res.x_model.tolist(), "f": res.f_model.tolist()}


if __name__ == "__main__":
    result = main(MPI.COMM_WORLD)
    if result["rank"] == 0:
        print(f"{result['n_evaluations']} evaluations, best f = {result['best_f']:.4g}")
