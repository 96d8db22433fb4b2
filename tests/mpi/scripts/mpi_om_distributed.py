"""Section ``om_distributed``, OpenMDAO on two processes (petsc4py): distributed point sets
against the serial model.

- FFDGroup(partitioned=True) with a partitioned mesh-node energy: outputs, fwd and rev
  totals (and the totals of the distributed mesh itself) against a serial Problem;
- MPhysGeometry(partitioned=True): distributed coordinates in, deformed ones out, totals
  with respect to global variables and to the incoming coordinates;
- a point outside the lattice on one rank only (outside="error"): every rank raises.
"""

import numpy as np
import openmdao.api as om


def ffd_case(comm):
    from mpi4py import MPI
    from mpi_models import deformation_case, ffd_problem
    from mpi_script import max_error

    from omffd.parallel import block_slice

    lat, nodes, vol, pilots, w, dX = deformation_case(n_nodes=1500)
    mine = block_slice(nodes.shape[0], comm)
    out = {}
    for mode in ("rev", "fwd"):
        serial = ffd_problem(MPI.COMM_SELF, lat, nodes, vol, pilots, w, mode=mode)
        dist = ffd_problem(comm, lat, nodes[mine], vol[mine], pilots, w[mine],
                           energy_comm=comm, partitioned=True, mode=mode)
        for p in (serial, dist):
            p.set_val("pilot_disp", dX)
            p.run_model()
        of = ["f", "mesh"] if mode == "fwd" else ["f"]  # rev: one solve per mesh entry
        got = dist.compute_totals(of, ["pilot_disp"])
        want = serial.compute_totals(of, ["pilot_disp"])
        check = dist.check_totals(["f"], ["pilot_disp"], method="fd", out_stream=None)
        out[mode] = {
            "mesh": max_error(dist.get_val("mesh"), serial.get_val("mesh")[mine]),
            "mesh_gathered": max_error(dist.get_val("mesh", get_remote=True),
                                       serial.get_val("mesh")),
            "f": max_error(dist.get_val("f"), serial.get_val("f")),
            "totals_f": max_error(got["f", "pilot_disp"], want["f", "pilot_disp"]),
            "totals_mesh": (max_error(got["mesh", "pilot_disp"], want["mesh", "pilot_disp"])
                            if mode == "fwd" else 0.0),
            "totals_vs_fd": max(e for v in check.values() for e in v["rel error"]
                                if e is not None),
        }
    return out


class MPhysModel(om.Group):
    """Distributed aero coordinates -> MPhysGeometry -> weighted sum."""

    def initialize(self):
        self.options.declare("points", types=np.ndarray)
        self.options.declare("weights", types=np.ndarray)
        self.options.declare("partitioned", types=bool)

    def setup(self):
        from mpi_models import WeightedSum

        from omffd.mphys import MPhysGeometry

        part = self.options["partitioned"]
        ivc = self.add_subsystem("mesh", om.IndepVarComp())
        ivc.add_output("x_aero0", self.options["points"].ravel(), distributed=part)
        self.add_subsystem("geometry", MPhysGeometry(partitioned=part))
        self.add_subsystem("sum", WeightedSum(weights=self.options["weights"].ravel(),
                                              partitioned=part))
        self.connect("mesh.x_aero0", "geometry.x_aero_in")
        self.connect("geometry.x_aero0", "sum.x")

    def configure(self):
        import omffd

        geo = self.geometry
        geo.nom_add_discipline_coords("aero")
        lat = omffd.Lattice.box([-0.1, 0.0, -0.15], [1.1, 4.0, 0.15], (4, 5, 3))
        geo.nom_add_lattice("wing", lat, pilots=[[0.3, 2.0, 0.06], [0.3, 3.0, -0.06]],
                            freeze=["j-"], regularization=1e-10)
        geo.nom_add_ref_axis("wing")
        geo.nom_add_global_dv("twist", "wing", "twist", n_control=2)
        geo.nom_add_pilot_dv("bump", "wing")


def mphys_case(comm):
    from mpi4py import MPI
    from mpi_script import max_error

    from omffd.parallel import block_slice

    rng = np.random.default_rng(5)
    pts = rng.uniform([0.0, 0.1, -0.05], [1.0, 3.9, 0.05], (301, 3))
    w = rng.standard_normal(pts.shape)
    mine = block_slice(pts.shape[0], comm)
    out = {}
    for mode in ("rev", "fwd"):
        probs = []
        for part, c, p, ww in ((False, MPI.COMM_SELF, pts, w), (True, comm, pts[mine],
                                                                 w[mine])):
            prob = om.Problem(MPhysModel(points=p, weights=ww, partitioned=part), comm=c,
                              reports=False)
            prob.model.add_design_var("geometry.twist")
            prob.model.add_design_var("geometry.bump")
            prob.model.add_design_var("mesh.x_aero0")
            prob.model.add_objective("sum.f")
            prob.setup(mode=mode)
            prob.set_val("geometry.twist", [2.0, -1.0])
            prob.set_val("geometry.bump", np.linspace(-0.01, 0.01, 6))
            prob.run_model()
            probs.append(prob)
        serial, dist = probs
        wrt = ["geometry.twist", "geometry.bump", "mesh.x_aero0"]
        got = dist.compute_totals(["sum.f"], wrt)
        want = serial.compute_totals(["sum.f"], wrt)
        out[mode] = {
            "coordinates": max_error(dist.get_val("geometry.x_aero0"),
                                     serial.get_val("geometry.x_aero0").reshape(-1, 3)[
                                         mine].ravel()),
            "f": max_error(dist.get_val("sum.f"), serial.get_val("sum.f")),
            "twist": max_error(got["sum.f", "geometry.twist"],
                               want["sum.f", "geometry.twist"]),
            "bump": max_error(got["sum.f", "geometry.bump"], want["sum.f", "geometry.bump"]),
            "coordinates_in": max_error(got["sum.f", "mesh.x_aero0"],
                                        want["sum.f", "mesh.x_aero0"]),
        }
    return out


def outside_error(comm):
    from mpi_script import error_message

    import omffd

    lat = omffd.Lattice.box([0.0, 0.0], [1.0, 1.0], (4, 4))
    pts = np.array([[0.5, 0.5], [0.2, 0.3]]) + (2.0 if comm.Get_rank() == 1 else 0.0)

    def build():
        prob = om.Problem(comm=comm, reports=False)
        prob.model.add_subsystem("l2m", omffd.om.LatticeToMeshComp(
            space=lat, points={"mesh": pts}, partitioned=True, outside="error"))
        prob.setup()

    return error_message(build)


def section(comm, out_dir):
    """Every check of the two-process OpenMDAO models on this rank."""
    return {"rank": comm.Get_rank(), "ffd": ffd_case(comm), "mphys": mphys_case(comm),
            "outside_error": outside_error(comm)}
