"""omffd.parallel without MPI: the serial behaviour of every helper (comm None)."""

import numpy as np
import pytest
import scipy.sparse as sp
from threadpoolctl import threadpool_info

import omffd
import omffd._parallel
from omffd.parallel import (
    CollectiveError,
    allreduce_sum,
    block_slice,
    check_comm,
    check_same,
    collective,
    global_max,
    global_median,
    global_size,
    is_parallel,
    thread_limit,
)


@pytest.mark.parametrize("n", [0, 1, 7, 10, 1001])
@pytest.mark.parametrize("size", [1, 2, 3, 8])
def test_block_slices_cover_the_items_in_rank_order_with_sizes_within_one(n, size):
    blocks = [block_slice(n, rank=r, size=size) for r in range(size)]
    assert np.array_equal(np.concatenate([np.arange(n)[b] for b in blocks]), np.arange(n))
    lengths = [b.stop - b.start for b in blocks]
    assert max(lengths) - min(lengths) <= 1


@pytest.mark.parametrize("kwargs, error, match", [
    ({"n": -1}, ValueError, r"^n must be an integer >= 0, got -1$"),
    ({"n": 2.0}, TypeError, r"^n must be an integer >= 0, got 2.0$"),
    ({"n": 4, "rank": 2, "size": 2}, ValueError, r"^rank must be an integer in 0..1, got 2$"),
    ({"n": 4, "rank": 0, "size": 0}, ValueError, r"^size must be an integer >= 1, got 0$"),
    ({"n": 4, "rank": "0", "size": 2}, TypeError, r"^rank must be an integer in 0..1, got '0'$"),
])
def test_block_slice_rejects_bad_arguments(kwargs, error, match):
    with pytest.raises(error, match=match):
        block_slice(**kwargs)


def test_block_slice_takes_numpy_integers():
    # n = points.shape[0] // 2 or a rank from an array used to be refused ("n must be an int")
    assert block_slice(np.int64(10), rank=np.int64(2), size=np.int32(3)) == slice(7, 10)


def test_serial_median_is_numpys_and_bad_values_are_refused(rng):
    v = rng.random(101)
    assert global_median(v, None) == np.median(v)
    with pytest.raises(ValueError, match="finite non-negative"):
        global_median([1.0, -2.0], None)
    with pytest.raises(ValueError, match="of no values"):
        global_median([], None)
    assert global_max([], None) == -np.inf and global_max([1.0, 3.0], None) == 3.0
    assert global_size(5, None) == 5


def test_serial_allreduce_is_a_copy_and_leaves_the_argument_alone():
    a = np.arange(6.0).reshape(2, 3)
    out = allreduce_sum(a, None)
    out[0, 0] = 99.0
    assert a[0, 0] == 0.0
    s = sp.random(5, 5, density=0.3, format="csr", random_state=0)
    t = allreduce_sum(s, None)
    assert t is not s and (t != s).nnz == 0


def test_check_comm_and_is_parallel():
    assert check_comm(None) is None and not is_parallel(None)
    with pytest.raises(TypeError, match=r"comm must be an mpi4py communicator .* got str"):
        check_comm("world")
    with pytest.raises(TypeError, match="energy_comm must be"):
        check_comm(3, name="energy_comm")


def test_collective_without_a_communicator_lets_the_exception_through():
    with pytest.raises(KeyError, match="x"):
        with collective(None, "a step"):
            raise KeyError("x")
    check_same(np.ones(3), None, "pilots")  # nothing to compare with


def test_collective_error_names_the_first_failing_rank_and_the_others():
    err = CollectiveError("setting up", {3: "ValueError: bad", 1: "TypeError: worse"})
    assert str(err) == "setting up failed on rank 1 (and on ranks [3]): TypeError: worse"
    assert err.failures == {1: "TypeError: worse", 3: "ValueError: bad"}


def test_thread_limit_holds_loops_and_blas_to_one_thread_and_restores_them():
    before = omffd._parallel.workers()
    with thread_limit(1):
        assert omffd._parallel.workers() == 1
        blas = [i for i in threadpool_info() if i["user_api"] == "blas"]
        assert all(i["num_threads"] == 1 for i in blas)
    assert omffd._parallel.workers() == before
    with pytest.raises(ValueError, match="n must be an int >= 1"):
        with thread_limit(0):
            pass


def test_environment_variable_holds_the_loops(monkeypatch):
    monkeypatch.setenv("OMFFD_NUM_THREADS", "1")
    assert omffd._parallel.workers() == 1
    monkeypatch.setenv("OMFFD_NUM_THREADS", "not a number")
    assert omffd._parallel.workers() == min(2, __import__("os").cpu_count() or 1)


def test_one_thread_gives_the_same_stiffness_as_two(rng):
    lat = omffd.Lattice.box([0, 0, 0], [1, 1, 1], (5, 5, 5))
    pts = rng.random((20000, 3))
    energy = omffd.EnergyDomain.points(pts)
    two = omffd.DirectManipulation(lat, [[0.5, 0.5, 0.5]], energy=energy, freeze="all").stiffness
    with thread_limit(1):
        one = omffd.DirectManipulation(lat, [[0.5, 0.5, 0.5]], energy=energy,
                                       freeze="all").stiffness
    assert np.abs(one - two).max() <= 1e-14 * np.abs(two).max()
