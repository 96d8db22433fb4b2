"""The scripts shown in docs/mpi.rst run under ``mpiexec -n 2`` and give the serial answers."""

import numpy as np

import omffd


def _serial_gradient():
    """The example's set-up, on one process with the whole mesh."""
    rng = np.random.default_rng(0)
    nodes = rng.random((100_000, 3)) * [4.0, 2.0, 1.0]
    volumes = np.full(nodes.shape[0], 8.0 / nodes.shape[0])
    lattice = omffd.Lattice.box([0, 0, 0], [4, 2, 1], (8, 6, 5), degree=3)
    pilots = [[1.0, 1.0, 0.5], [2.0, 1.0, 0.5], [3.0, 1.0, 0.5]]
    dm = omffd.DirectManipulation(lattice, pilots, freeze="all",
                                  energy=omffd.EnergyDomain.mesh_nodes(nodes, volumes))
    v = np.zeros_like(nodes)
    v[:, 2] = 1.0
    return (dm.operator.T @ lattice.embed(nodes).rmatvec(v).ravel()).reshape(3, 3)


def test_deformation_example_gives_the_serial_gradient_on_every_rank(mpi4py_only):
    ranks = mpi4py_only["example_deform"]
    assert sum(r["nodes"] for r in ranks) == 100_000
    want = _serial_gradient()
    for r in ranks:
        assert r["pilot_rmse"] < 1e-14
        np.testing.assert_allclose(r["gradient"], want, rtol=1e-12, atol=1e-9)
        assert r["mean_z_shift"] == ranks[0]["mean_z_shift"] > 0


def test_driver_example_spreads_its_batches_and_agrees_on_every_rank(mpi4py_only):
    ranks = mpi4py_only["example_driver"]
    for r in ranks:
        assert r["n_evaluations"] == 16
        assert r["x"] == ranks[0]["x"] and r["f"] == ranks[0]["f"]
    assert ranks[0]["best_f"] < 0.05  # the minimum is 0 at (0.3, -0.2)
