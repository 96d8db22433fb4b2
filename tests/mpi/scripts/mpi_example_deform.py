"""Deform a partitioned mesh on every rank: ``mpiexec -n 2 python mpi_example_deform.py``.

Each rank holds its part of the mesh nodes (here a block of a random cloud; a CFD solver
gives each rank its partition). The elastic energy is integrated over all the nodes (Eq.
(39)): every rank assembles the stiffness of its own nodes, the shares are summed, and every
rank solves the same small KKT system. Each rank moves its own nodes, and the gradient of a
function of all the nodes is summed over the ranks.
"""

import numpy as np
from mpi4py import MPI

import omffd
from omffd.parallel import allreduce_sum, block_slice, thread_limit


def main(comm):
    rng = np.random.default_rng(0)
    nodes = rng.random((100_000, 3)) * [4.0, 2.0, 1.0]  # the whole mesh, for the example
    volumes = np.full(nodes.shape[0], 8.0 / nodes.shape[0])
    mine = block_slice(nodes.shape[0], comm)  # this rank's partition
    local, local_volumes = nodes[mine], volumes[mine]

    lattice = omffd.Lattice.box([0, 0, 0], [4, 2, 1], (8, 6, 5), degree=3)
    pilots = [[1.0, 1.0, 0.5], [2.0, 1.0, 0.5], [3.0, 1.0, 0.5]]  # the same on every rank
    with thread_limit(1):  # the ranks share the cores: one thread each
        embedding = lattice.embed(local)  # only this rank's nodes
        energy = omffd.EnergyDomain.mesh_nodes(local, local_volumes, p=1.0, comm=comm)
        dm = omffd.DirectManipulation(lattice, pilots, energy=energy, freeze="all")

        dX = np.array([[0.0, 0.0, 0.05], [0.0, 0.0, 0.1], [0.0, 0.0, 0.05]])
        dP = dm.solve(dX)  # skip mode: the same dP on every rank
        moved = embedding.deform(dP)  # this rank's nodes, deformed

        # reverse mode: d(sum of z over all nodes) / d(dX), summed over the ranks
        v = np.zeros_like(local)
        v[:, 2] = 1.0
        g_dP = allreduce_sum(embedding.rmatvec(v), comm)
        g_dX = (dm.operator.T @ g_dP.ravel()).reshape(dX.shape)
    return {"rank": comm.Get_rank(), "nodes": int(local.shape[0]),
            "pilot_rmse": dm.pilot_rmse(dX, dP), "mean_z_shift": float(
                comm.allreduce(float(np.sum(moved[:, 2] - local[:, 2]))) / nodes.shape[0]),
            "gradient": g_dX.tolist()}


if __name__ == "__main__":
    result = main(MPI.COMM_WORLD)
    if result["rank"] == 0:
        print(result)
