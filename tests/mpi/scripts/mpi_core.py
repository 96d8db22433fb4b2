"""Section ``core``: the distributed deformation core against the serial result.

Each rank builds the serial reference from the whole mesh (comm=None) and the distributed
one from its block of the nodes (comm=COMM_WORLD), and reports the largest differences.
"""

import numpy as np


def lattice_case(comm, split):
    from mpi_script import max_error

    import omffd
    from omffd.parallel import allreduce_sum

    rng = np.random.default_rng(7)
    lat = omffd.Lattice.box([0.0, 0.0, 0.0], [2.0, 1.0, 1.0], (6, 5, 4), degree=3)
    nodes = rng.random((3000, 3)) * [2.2, 1.1, 1.1] - 0.05  # some outside the lattice
    volumes = rng.uniform(0.5, 2.0, nodes.shape[0]) / nodes.shape[0]
    pilots = [[0.4, 0.5, 0.5], [1.0, 0.3, 0.6], [1.6, 0.7, 0.4], [1.0, 0.5, 0.2]]
    dX = rng.standard_normal((4, 3)) * 0.02
    mine = split(nodes.shape[0])

    serial_energy = omffd.EnergyDomain.mesh_nodes(nodes, volumes)
    serial = omffd.DirectManipulation(lat, pilots, energy=serial_energy, freeze="all")
    energy = omffd.EnergyDomain.mesh_nodes(nodes[mine], volumes[mine], comm=comm)
    dist = omffd.DirectManipulation(lat, pilots, energy=energy, freeze="all")

    emb_serial, emb = lat.embed(nodes), lat.embed(nodes[mine])
    dP_serial, dP = serial.solve(dX), dist.solve(dX)
    v = rng.standard_normal(nodes.shape)
    reverse = allreduce_sum(emb.rmatvec(v[mine]), comm)
    every_dP = comm.allgather(dP)
    return {
        "n_local": int(nodes[mine].shape[0]),
        "weights": max_error(energy.integration_weights,
                             serial_energy.integration_weights[mine]),
        "stiffness": max_error(dist.stiffness, serial.stiffness),
        "operator": max_error(dist.operator, serial.operator),
        "dP": max_error(dP, dP_serial),
        "dP_same_on_ranks": all(np.array_equal(d, every_dP[0]) for d in every_dP),
        "deformed": max_error(emb.deform(dP), emb_serial.deform(dP_serial)[mine]),
        "reverse": max_error(reverse, emb_serial.rmatvec(v)),
        "comm_property": dist.comm is comm,
    }


def other_energies(comm, split):
    from mpi_script import max_error

    import omffd

    rng = np.random.default_rng(11)
    out = {}
    # distance energy (Eq. (40)): d0 and the floor from all ranks' points
    lat = omffd.Lattice.box([0.0, 0.0], [2.0, 1.0], (7, 6), degree=3)
    pts = rng.random((2001, 2)) * [2.0, 1.0]
    w = np.full(pts.shape[0], 1.0 / pts.shape[0])
    surface = np.c_[np.linspace(0.5, 1.5, 40), np.full(40, 0.5)]
    mine = split(pts.shape[0])
    ser = omffd.EnergyDomain.distance(pts, w, surface)
    dis = omffd.EnergyDomain.distance(pts[mine], w[mine], surface, comm=comm)
    out["distance_weights"] = max_error(dis.integration_weights, ser.integration_weights[mine])
    pilots = [[0.6, 0.5], [1.0, 0.5], [1.4, 0.5]]
    dX = [[0.0, 0.03], [0.0, -0.02], [0.01, 0.0]]
    a = omffd.DirectManipulation(lat, pilots, energy=ser, freeze="all").solve(dX)
    b = omffd.DirectManipulation(lat, pilots, energy=dis, freeze="all").solve(dX)
    out["distance_dP"] = max_error(b, a)
    # corotational energy over partitioned points: a sum over ranks at every iteration
    cm_ser = omffd.CorotationalManipulation(lat, pilots, energy=omffd.EnergyDomain.points(
        pts, w), freeze="all")
    cm_dis = omffd.CorotationalManipulation(lat, pilots, energy=omffd.EnergyDomain.points(
        pts[mine], w[mine], comm=comm), freeze="all")
    big = [[0.0, 0.15], [0.0, 0.0], [0.05, -0.1]]
    out["corotational_dP"] = max_error(cm_dis.solve(big), cm_ser.solve(big))
    out["corotational_energy"] = max_error(cm_dis.energy(cm_dis.solve(big)),
                                           cm_ser.energy(cm_ser.solve(big)))
    out["corotational_jacobian"] = max_error(cm_dis.jacobian(big), cm_ser.jacobian(big))
    # RBF centres with the energy over partitioned mesh nodes (Eq. (36))
    centres = rng.random((30, 2)) * [2.0, 1.0]
    rbf = omffd.RBFSpace(centres)
    ser = omffd.DirectManipulation(rbf, centres[:3], energy=omffd.EnergyDomain.points(pts, w))
    dis = omffd.DirectManipulation(rbf, centres[:3], energy=omffd.EnergyDomain.points(
        pts[mine], w[mine], comm=comm))
    dXr = rng.standard_normal((3, 2)) * 0.01
    out["rbf_dP"] = max_error(dis.solve(dXr), ser.solve(dXr))
    return out


def statistics(comm):
    from omffd.parallel import block_slice, global_max, global_median

    rng = np.random.default_rng(3)
    out = {}
    for name, values in [("odd", rng.random(1001)), ("even", rng.random(1000)),
                         ("ties", rng.integers(0, 5, 400).astype(float)),
                         ("tiny", np.array([0.0, 5e-324, 1e-300, 2.0, 1e300])),
                         ("one_rank_only", rng.random(7))]:
        part = (values[block_slice(values.size, comm)] if name != "one_rank_only" else
                (values if comm.Get_rank() == 0 else values[:0]))
        out[name] = [global_median(part, comm), float(np.median(values))]
    out["max"] = [global_max(np.zeros(0) if comm.Get_rank() else np.ones(2), comm), 1.0]
    return out


def errors(comm):
    from mpi_script import error_message

    import omffd

    rank = comm.Get_rank()
    lat = omffd.Lattice.box([0.0, 0.0], [1.0, 1.0], (5, 5))
    pts = np.random.default_rng(rank).random((50, 2))
    vol = np.full(50, 0.02)
    if rank == 1:
        vol[3] = -1.0  # a bad control volume on rank 1 only
    out = {"bad_volume": error_message(
        lambda: omffd.EnergyDomain.mesh_nodes(pts, vol, comm=comm))}
    energy = omffd.EnergyDomain.points(pts, comm=comm)
    pilots = [[0.5, 0.5], [0.3 + 0.1 * rank, 0.2]]  # taken from local data: differ by rank
    out["pilots_differ"] = error_message(
        lambda: omffd.DirectManipulation(lat, pilots, energy=energy))
    out["box_with_comm"] = error_message(lambda: omffd.EnergyDomain("box", comm=comm))
    out["not_a_comm"] = error_message(lambda: omffd.EnergyDomain.points(pts, comm="world"))
    empty = np.zeros((0, 2)) if rank == 1 else pts
    out["all_outside"] = error_message(lambda: omffd.DirectManipulation(
        lat, [[0.5, 0.5]], energy=omffd.EnergyDomain.points(empty + 5.0, comm=comm)))
    return out


def section(comm, out_dir):
    """Every check of the distributed core on this rank."""
    from omffd.parallel import block_slice

    rank, size = comm.Get_rank(), comm.Get_size()
    result = {"rank": rank}
    result["blocks"] = lattice_case(comm, lambda n: block_slice(n, comm))
    # an uneven split: the last rank holds no node at all
    result["empty_rank"] = lattice_case(
        comm, lambda n: slice(0, n) if rank == 0 else slice(n, n))
    result["strided"] = lattice_case(comm, lambda n: np.arange(rank, n, size))
    result["other"] = other_energies(comm, lambda n: block_slice(n, comm))
    result["statistics"] = statistics(comm)
    result["errors"] = errors(comm)
    return result
