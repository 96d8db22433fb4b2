"""OpenMDAO pieces shared by the MPI scripts: a weighted sum over a (distributed) mesh."""

import numpy as np
import openmdao.api as om


class WeightedSum(om.ExplicitComponent):
    """``f = sum(w * x)`` over all ranks; ``x`` distributed when ``partitioned`` (matrix-free)."""

    def initialize(self):
        self.options.declare("weights", types=np.ndarray, recordable=False)
        self.options.declare("partitioned", default=False, types=bool)

    def setup(self):
        w = self.options["weights"]
        self.add_input("x", shape=w.shape, distributed=self.options["partitioned"])
        self.add_output("f")

    def _sum(self, value):
        if self.options["partitioned"] and self.comm.size > 1:
            return self.comm.allreduce(value)
        return value

    def compute(self, inputs, outputs):
        outputs["f"] = self._sum(float(np.sum(self.options["weights"] * inputs["x"])))

    def compute_jacvec_product(self, inputs, d_inputs, d_outputs, mode):
        w = self.options["weights"]
        if "x" not in d_inputs:
            return
        if mode == "fwd":
            d_outputs["f"] += self._sum(float(np.sum(w * d_inputs["x"])))
        else:  # a serial output of a distributed input: no sum (OpenMDAO's convention)
            d_inputs["x"] += w * d_outputs["f"]


def deformation_case(seed=0, n_nodes=2000):
    """A lattice, mesh nodes with control volumes, pilots and a weight per coordinate."""
    import omffd

    rng = np.random.default_rng(seed)
    lat = omffd.Lattice.box([0.0, 0.0, 0.0], [2.0, 1.0, 1.0], (6, 5, 5), degree=3)
    nodes = rng.random((n_nodes, 3)) * [2.1, 1.0, 1.0]
    volumes = rng.uniform(0.5, 1.5, n_nodes) / n_nodes
    pilots = np.array([[0.5, 0.5, 0.5], [1.0, 0.4, 0.6], [1.5, 0.6, 0.5]])
    weights = rng.standard_normal((n_nodes, 3))
    dX = rng.standard_normal((3, 3)) * 0.02
    return lat, nodes, volumes, pilots, weights, dX


def ffd_problem(comm, lat, nodes, volumes, pilots, weights, energy_comm=None,
                partitioned=False, mode="rev"):
    """Problem ``pilot_disp -> FFDGroup -> mesh -> f`` on ``comm``."""
    import omffd

    prob = om.Problem(comm=comm, reports=False)
    energy = omffd.EnergyDomain.mesh_nodes(nodes, volumes, comm=energy_comm)
    prob.model.add_subsystem("ffd", omffd.om.FFDGroup(
        space=lat, pilots=pilots, energy=energy, freeze="all", points={"mesh": nodes},
        partitioned=partitioned, max_explicit_size=0), promotes=["*"])
    prob.model.add_subsystem("sum", WeightedSum(weights=weights, partitioned=partitioned),
                             promotes=["f"])
    prob.model.connect("mesh", "sum.x")
    prob.model.add_design_var("pilot_disp")
    prob.model.add_objective("f")
    prob.setup(mode=mode)
    return prob
