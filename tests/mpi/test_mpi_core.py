"""Distributed deformation core under ``mpiexec -n 2`` equals the serial one to round-off.

Each rank embeds only its partition of the mesh nodes and integrates the energy over them
(an EnergyDomain with the communicator); the stiffness shares are summed, every rank solves
the same KKT system, updates its own nodes, and the reverse products summed over the ranks
equal the serial ``b^T v``. Errors of one rank are raised on every rank (no deadlock).
"""

import pytest

TOL = 1e-13


@pytest.fixture(scope="module")
def core(mpi4py_only):
    return {"ranks": mpi4py_only["core"]}


@pytest.mark.parametrize("split", ["blocks", "empty_rank", "strided"])
def test_distributed_stiffness_operator_and_deformation_equal_serial(core, split):
    ranks = [r[split] for r in core["ranks"]]
    assert sum(r["n_local"] for r in ranks) == 3000
    for r in ranks:
        assert r["weights"] == 0.0  # the global median V_0 is exact
        for key in ("stiffness", "operator", "dP", "deformed", "reverse"):
            assert r[key] < TOL, (split, key, r[key])
        assert r["dP_same_on_ranks"] and r["comm_property"]


def test_distance_corotational_and_rbf_energies_equal_serial(core):
    for r in core["ranks"]:
        other = r["other"]
        assert other["distance_weights"] == 0.0
        for key in ("distance_dP", "corotational_dP", "corotational_energy",
                    "corotational_jacobian", "rbf_dP"):
            assert other[key] < TOL, (key, other[key])


def test_global_median_equals_numpy_median_of_all_ranks_values(core):
    for r in core["ranks"]:
        for name, (got, want) in r["statistics"].items():
            assert got == want, name


def test_an_error_on_one_rank_is_raised_on_every_rank_with_its_origin(core):
    r0, r1 = (r["errors"] for r in core["ranks"])
    assert r1["bad_volume"] == "ValueError: volumes must be finite and positive"
    assert r0["bad_volume"].startswith("CollectiveError: EnergyDomain.mesh_nodes failed on "
                                       "rank 1: ValueError: volumes must be finite")
    for r in (r0, r1):
        assert r["pilots_differ"] == ("ValueError: pilots must be the same on every rank; "
                                      "ranks [1] differ from rank 0")
        assert r["box_with_comm"].startswith("ValueError: comm applies to energies over points")
        assert r["not_a_comm"].startswith("TypeError: comm must be an mpi4py communicator")
        assert r["all_outside"] == ("ValueError: no energy integration point lies inside the "
                                    "space")
