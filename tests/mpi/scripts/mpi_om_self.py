"""Section ``om_self``, mpi4py only: one OpenMDAO Problem per rank on COMM_SELF.

Each rank's FFDGroup holds its partition of the mesh and an energy over its nodes with the
world communicator, so the manipulation (stiffness summed over the ranks) is the serial one;
the ranks' totals of their partial objectives sum to the serial total.
"""



def section(comm, out_dir):
    """One Problem per rank on COMM_SELF, the energy over ``comm``; this rank's results."""
    from mpi4py import MPI
    from mpi_models import deformation_case, ffd_problem
    from mpi_script import error_message, max_error

    from omffd.parallel import allreduce_sum, block_slice

    lat, nodes, vol, pilots, w, dX = deformation_case()
    mine = block_slice(nodes.shape[0], comm)
    result = {"rank": comm.Get_rank()}
    for mode in ("rev", "fwd"):
        serial = ffd_problem(MPI.COMM_SELF, lat, nodes, vol, pilots, w, mode=mode)
        local = ffd_problem(MPI.COMM_SELF, lat, nodes[mine], vol[mine], pilots, w[mine],
                            energy_comm=comm, mode=mode)
        for p in (serial, local):
            p.set_val("pilot_disp", dX)
            p.run_model()
        total = allreduce_sum(local.compute_totals(["f"], ["pilot_disp"])["f", "pilot_disp"],
                              comm)
        want = serial.compute_totals(["f"], ["pilot_disp"])["f", "pilot_disp"]
        check = local.check_totals(["f"], ["pilot_disp"], method="fd", out_stream=None)
        fd = max(e for v in check.values() for e in v["rel error"] if e is not None)
        result[mode] = {
            "mesh": max_error(local.get_val("mesh"), serial.get_val("mesh")[mine]),
            "lattice_disp": max_error(local.get_val("lattice_disp"),
                                      serial.get_val("lattice_disp")),
            "f": max_error(comm.allreduce(float(local.get_val("f")[0])),
                           float(serial.get_val("f")[0])),
            "totals": max_error(total, want),
            "local_totals_vs_fd": float(fd),
        }
    result["petsc4py"] = _has_petsc()
    if not result["petsc4py"]:  # what OpenMDAO says on more than one process without it
        result["world_problem"] = error_message(lambda: ffd_problem(
            comm, lat, nodes[mine], vol[mine], pilots, w[mine], energy_comm=comm,
            partitioned=True))
    return result


def _has_petsc():
    try:
        import petsc4py  # noqa: F401
    except ImportError:
        return False
    return True

