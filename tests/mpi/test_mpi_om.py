"""OpenMDAO with partitioned meshes under ``mpiexec -n 2``: values and totals equal serial.

Without petsc4py (simulated by blocking its import) the mpi4py-only path still works: one
Problem per rank on COMM_SELF, the energy summed over the world communicator; OpenMDAO
refuses a Problem on two processes then, with its own message. With petsc4py, the
partitioned FFDGroup and MPhysGeometry run on two processes with distributed variables.
"""

import pytest

TOL = 1e-13
FD_TOL = 1e-6


def test_without_petsc4py_one_problem_per_rank_on_comm_self_with_the_world_energy(
        mpi4py_only):
    for r in mpi4py_only["om_self"]:
        for mode in ("rev", "fwd"):
            m = r[mode]
            for key in ("mesh", "lattice_disp", "f", "totals"):
                assert m[key] < TOL, (mode, key, m[key])
            assert m["local_totals_vs_fd"] < FD_TOL
        assert not r["petsc4py"]
        assert r["world_problem"].endswith("Attempting to run in parallel under MPI but "
                                           "PETScVector could not be imported.")


@pytest.fixture(scope="module")
def distributed(with_petsc):
    return {"ranks": with_petsc["om_distributed"]}


def test_partitioned_ffd_group_values_and_totals_equal_serial(distributed):
    for r in distributed["ranks"]:
        for mode in ("rev", "fwd"):
            m = r["ffd"][mode]
            for key in ("mesh", "mesh_gathered", "f", "totals_f", "totals_mesh"):
                assert m[key] < TOL, (mode, key, m[key])
            assert m["totals_vs_fd"] < FD_TOL


def test_mphys_geometry_takes_distributed_coordinates(distributed):
    for r in distributed["ranks"]:
        for mode in ("rev", "fwd"):
            for key, err in r["mphys"][mode].items():
                assert err < TOL, (mode, key, err)


def test_a_point_outside_on_one_rank_stops_every_rank(distributed):
    r0, r1 = (r["outside_error"] for r in distributed["ranks"])
    assert r0.startswith("CollectiveError: 'l2m' <class LatticeToMeshComp>: embedding the "
                         "point sets failed on rank 1: ValueError:")
    assert r1.startswith("ValueError: 'l2m' <class LatticeToMeshComp>: point set 'mesh': 2 of "
                         "2 points lie outside")
