import os
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from omffd.io import Plot3DGrid, read_plot3d, write_plot3d


def make_blocks(dim, nblocks, seed=0):
    rng = np.random.default_rng(seed)
    shapes = [(4, 3), (2, 5), (1, 3)] if dim == 2 else [(3, 4, 2), (2, 2, 5), (1, 3, 1)]
    return [
        rng.standard_normal(shape + (dim,)) * 10.0 ** rng.integers(-3, 4)
        for shape in shapes[:nblocks]
    ]


def make_iblank(blocks, seed=1):
    rng = np.random.default_rng(seed)
    return [rng.integers(-3, 4, b.shape[:-1]) for b in blocks]


def rounded(block, precision):
    return block.astype(np.float32).astype(np.float64) if precision == "single" else block


def write_text(tmp_path, text, name="grid.xyz"):
    path = tmp_path / name
    path.write_text(text)
    return path


def write_bytes(tmp_path, data, name="grid.xyz"):
    path = tmp_path / name
    path.write_bytes(data)
    return path


def record(payload):
    marker = np.array([len(payload)], "<i4").tobytes()
    return marker + payload + marker


@pytest.mark.parametrize("with_iblank", [False, True], ids=["no-iblank", "iblank"])
@pytest.mark.parametrize("precision", ["single", "double"])
@pytest.mark.parametrize("binary", [False, True], ids=["ascii", "binary"])
@pytest.mark.parametrize("nblocks", [1, 3])
@pytest.mark.parametrize("dim", [2, 3])
def test_round_trip_is_lossless(tmp_path, dim, nblocks, binary, precision, with_iblank):
    blocks = make_blocks(dim, nblocks)
    iblank = make_iblank(blocks) if with_iblank else None
    path = tmp_path / "grid.xyz"
    write_plot3d(path, blocks, binary=binary, precision=precision, iblank=iblank)
    grid = read_plot3d(path)
    assert isinstance(grid, Plot3DGrid)
    assert len(grid) == nblocks and grid.dim == dim and grid.binary is binary
    assert grid.precision == (precision if binary else "double")
    for got, want in zip(grid.blocks, blocks):
        assert got.dtype == np.float64 and got.shape == want.shape
        np.testing.assert_array_equal(rounded(got, precision), rounded(want, precision))
    if with_iblank:
        for got, want in zip(grid.iblank, iblank):
            assert got.dtype == np.int32
            np.testing.assert_array_equal(got, want)
    else:
        assert grid.iblank is None
    assert os.listdir(tmp_path) == ["grid.xyz"]  # no temporary file left behind


@given(
    dim=st.sampled_from([2, 3]),
    binary=st.booleans(),
    with_iblank=st.booleans(),
    data=st.data(),
)
@settings(max_examples=40, deadline=None)
def test_round_trip_property_random_blocks(tmp_path_factory, dim, binary, with_iblank, data):
    nblocks = data.draw(st.integers(1, 3))
    blocks, iblank = [], []
    for _ in range(nblocks):
        shape = data.draw(hnp.array_shapes(min_dims=dim, max_dims=dim, min_side=1, max_side=4))
        floats = st.floats(-1e300, 1e300, allow_nan=False, allow_infinity=False)
        blocks.append(data.draw(hnp.arrays(np.float64, shape + (dim,), elements=floats)))
        iblank.append(data.draw(hnp.arrays(np.int32, shape)))
    path = tmp_path_factory.mktemp("p3d") / "grid.xyz"
    write_plot3d(path, blocks, binary=binary, iblank=iblank if with_iblank else None)
    grid = read_plot3d(path)
    for got, want in zip(grid.blocks, blocks):
        np.testing.assert_array_equal(got, want)
    if with_iblank:
        for got, want in zip(grid.iblank, iblank):
            np.testing.assert_array_equal(got, want)


def test_natural_index_order_and_fortran_file_order(tmp_path):
    ni, nj, nk = 3, 2, 2
    i, j, k = np.meshgrid(np.arange(ni), np.arange(nj), np.arange(nk), indexing="ij")
    block = np.stack([i, 10 * j, 100 * k], axis=-1).astype(float)
    path = tmp_path / "grid.xyz"
    write_plot3d(path, [block])
    values = np.array(path.read_text().split(), float)[4:]
    np.testing.assert_array_equal(values[:ni], [0, 1, 2])  # x, i fastest
    np.testing.assert_array_equal(values[ni * nj * nk :][: ni + 1], [0, 0, 0, 10])  # y
    np.testing.assert_array_equal(read_plot3d(path).blocks[0], block)


def test_reads_ascii_single_grid_without_block_count(tmp_path):
    block = make_blocks(3, 1)[0]
    ni, nj, nk, _ = block.shape
    body = " ".join(repr(v) for v in block.transpose(3, 2, 1, 0).ravel().tolist())
    path = write_text(tmp_path, f"{ni} {nj} {nk}\n{body}\n")
    np.testing.assert_array_equal(read_plot3d(path).blocks[0], block)


def test_reads_ascii_2d_single_grid_with_fortran_exponents(tmp_path):
    path = write_text(tmp_path, "2 1\n1.0D+00 2.5d-01\n0.0D0 -3.0D+01\n")
    block = read_plot3d(path).blocks[0]
    np.testing.assert_array_equal(block, [[[1.0, 0.0]], [[0.25, -30.0]]])


def test_reads_ascii_block_dimensions_all_on_one_line(tmp_path):
    blocks = make_blocks(3, 2)
    path = tmp_path / "grid.xyz"
    write_plot3d(path, blocks)
    lines = path.read_text().split("\n")
    path.write_text("\n".join([lines[0], lines[1] + " " + lines[2]] + lines[3:]))
    grid = read_plot3d(path)
    for got, want in zip(grid.blocks, blocks):
        np.testing.assert_array_equal(got, want)


def test_reads_binary_single_grid_without_block_count(tmp_path):
    block = make_blocks(2, 1)[0]
    data = record(np.array(block.shape[:-1], "<i4").tobytes())
    data += record(np.ascontiguousarray(block.T, "<f4").tobytes())
    grid = read_plot3d(write_bytes(tmp_path, data))
    assert grid.precision == "single" and grid.iblank is None
    np.testing.assert_array_equal(grid.blocks[0], rounded(block, "single"))


def test_write_accepts_grid_and_single_array_and_does_not_modify_input(tmp_path):
    block = make_blocks(3, 1)[0]
    copy = block.copy()
    path = tmp_path / "grid.xyz"
    write_plot3d(path, block, iblank=[np.ones(block.shape[:-1], int)])
    np.testing.assert_array_equal(block, copy)
    grid = read_plot3d(path)
    write_plot3d(path, grid, binary=True)
    again = read_plot3d(path)
    np.testing.assert_array_equal(again.blocks[0], block)
    np.testing.assert_array_equal(again.iblank[0], 1)


def test_write_dim3_promotes_2d_blocks_and_dim2_reads_back(tmp_path):
    block = make_blocks(2, 1)[0]
    path = tmp_path / "grid.xyz"
    write_plot3d(path, [block], dim=3, binary=True)
    grid = read_plot3d(path)
    assert grid.blocks[0].shape == block.shape[:2] + (1, 3)
    np.testing.assert_array_equal(grid.blocks[0][:, :, 0, :2], block)
    write_plot3d(path, grid.blocks, dim=2)
    np.testing.assert_array_equal(read_plot3d(path, dim=2).blocks[0], block)


def test_failed_write_keeps_old_file_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "grid.xyz"
    write_plot3d(path, make_blocks(2, 1))
    before = path.read_bytes()
    with pytest.raises(ValueError, match=r"blocks\[1\] must have shape"):
        write_plot3d(path, make_blocks(2, 1) + [np.zeros((2, 2))])
    assert path.read_bytes() == before
    assert os.listdir(tmp_path) == ["grid.xyz"]


# ------------------------------------------------------------------------------------------
# malformed files
# ------------------------------------------------------------------------------------------


def test_empty_file(tmp_path):
    path = write_text(tmp_path, " \n")
    with pytest.raises(ValueError, match=r"grid\.xyz' is empty"):
        read_plot3d(path)


def test_ascii_truncated_block(tmp_path):
    path = tmp_path / "grid.xyz"
    write_plot3d(path, make_blocks(3, 3))
    path.write_text(path.read_text().rsplit(maxsplit=5)[0])
    # block 2 is 1x3x1: 9 coordinates, 4 left
    with pytest.raises(
        ValueError,
        match=r"grid\.xyz': block 2 of 3 \(0-based\) is truncated; expected 9 "
        r"values \(coordinates of 1x3x1 nodes\), found 4",
    ):
        read_plot3d(path)


def test_ascii_too_many_values(tmp_path):
    path = write_text(tmp_path, "1\n2 1\n0 1 0 0 7 7 7\n")
    with pytest.raises(
        ValueError,
        match=r"too many values; the header declares 1 2-D block\(s\) needing 4 "
        r"values \(6 with iblank\), found 7",
    ):
        read_plot3d(path)


def test_ascii_non_numeric_value(tmp_path):
    path = write_text(tmp_path, "2\n2 1\n1 1\n0 1\n0 0\n5 abc\n")
    with pytest.raises(
        ValueError, match=re.escape("non-numeric value 'abc' at line 6 (block 1 of 2, 0-based)")
    ):
        read_plot3d(path)


def test_ascii_invalid_header(tmp_path):
    path = write_text(tmp_path, "1\n2 -1\n0 1\n")
    with pytest.raises(
        ValueError, match=r"invalid header for a 2-D grid; expected the number of blocks"
    ):
        read_plot3d(path)


def test_ascii_ambiguous_one_line_file_needs_dim(tmp_path):
    path = write_text(tmp_path, "1 1 2 0 1 2 3 4 5")
    with pytest.raises(
        ValueError,
        match=r"can be read as 1 2-D block\(s\) with a block count or 1 3-D "
        r"block\(s\) without a block count; pass dim= to read_plot3d",
    ):
        read_plot3d(path)
    grid = read_plot3d(path, dim=3)
    assert grid.shapes == [(1, 1, 2)] and grid.iblank is None
    grid = read_plot3d(path, dim=2)
    assert grid.shapes == [(1, 2)]
    np.testing.assert_array_equal(grid.iblank[0], [[4, 5]])


def test_ascii_non_integer_iblank(tmp_path):
    path = write_text(tmp_path, "1\n2 1\n0 1 0 0 1 0.5\n")
    with pytest.raises(
        ValueError, match=r"iblank of block 0 \(0-based\) holds a non-integer value 0\.5 at node 1"
    ):
        read_plot3d(path)


def test_ascii_wrong_dim_hint(tmp_path):
    path = tmp_path / "grid.xyz"
    write_plot3d(path, make_blocks(2, 1))
    with pytest.raises(ValueError, match=r"invalid header for a 3-D grid; expected the number"):
        read_plot3d(path, dim=3)


def test_binary_truncated_block(tmp_path):
    path = tmp_path / "grid.xyz"
    write_plot3d(path, make_blocks(3, 3), binary=True)
    data = path.read_bytes()
    path.write_bytes(data[:-10])
    offset = len(data) - (3 * 3 * 8 + 8)
    with pytest.raises(
        ValueError,
        match=rf"the block 2 \(0-based\) record at byte offset {offset} is truncated; "
        rf"expected 80 bytes with markers, found 70",
    ):
        read_plot3d(path)


def test_binary_mismatched_record_markers(tmp_path):
    path = tmp_path / "grid.xyz"
    write_plot3d(path, make_blocks(2, 1), binary=True)
    data = bytearray(path.read_bytes())
    data[-4:] = np.array([7], "<i4").tobytes()
    path.write_bytes(bytes(data))
    with pytest.raises(
        ValueError, match=r"mismatched markers \(leading 192, trailing 7 at byte offset 224"
    ):
        read_plot3d(path)


def test_binary_record_length_fits_no_precision(tmp_path):
    data = record(np.array([1], "<i4").tobytes()) + record(np.array([2, 1], "<i4").tobytes())
    data += record(b"\0" * 20)
    path = write_bytes(tmp_path, data)
    with pytest.raises(
        ValueError,
        match=r"block 0 \(0-based\) record at byte offset 28 has 20 bytes; expected "
        r"16, 24, 32, 40 for 2x1 nodes",
    ):
        read_plot3d(path)


def test_binary_inconsistent_precision_between_blocks(tmp_path):
    blocks = make_blocks(2, 2)
    data = record(np.array([2], "<i4").tobytes())
    data += record(np.array([b.shape[:-1] for b in blocks], "<i4").tobytes())
    data += record(np.ascontiguousarray(blocks[0].T).tobytes())
    data += record(np.ascontiguousarray(blocks[1].T, "<f4").tobytes())
    with pytest.raises(
        ValueError,
        match=r"block 1 \(0-based\) record .* has 80 bytes; expected 160 \(double "
        r"precision as in block 0\) for 2x5 nodes",
    ):
        read_plot3d(write_bytes(tmp_path, data))


def test_binary_bad_block_count_and_dimensions(tmp_path):
    data = record(np.array([0], "<i4").tobytes())
    with pytest.raises(ValueError, match=r"number of blocks must be positive, found 0 at byte"):
        read_plot3d(write_bytes(tmp_path, data))
    data = record(np.array([2], "<i4").tobytes()) + record(np.array([2, 1, 3], "<i4").tobytes())
    with pytest.raises(
        ValueError,
        match=r"block dimensions record at byte offset 12 has 12 bytes; expected 16 "
        r"\(2-D\) or 24 \(3-D\) for 2 blocks",
    ):
        read_plot3d(write_bytes(tmp_path, data))
    data = record(np.array([1], "<i4").tobytes()) + record(np.array([2, 0], "<i4").tobytes())
    with pytest.raises(ValueError, match=r"block 0 \(0-based\) has non-positive dimensions"):
        read_plot3d(write_bytes(tmp_path, data))


def test_binary_trailing_bytes(tmp_path):
    path = tmp_path / "grid.xyz"
    write_plot3d(path, make_blocks(2, 1), binary=True)
    size = path.stat().st_size
    path.write_bytes(path.read_bytes() + b"\1\2\3")
    with pytest.raises(
        ValueError,
        match=rf"3 unexpected trailing bytes after the last block, at byte offset "
        rf"{size}",
    ):
        read_plot3d(path)


def test_binary_dim_mismatch(tmp_path):
    path = tmp_path / "grid.xyz"
    write_plot3d(path, make_blocks(3, 1), binary=True)
    with pytest.raises(ValueError, match=r"holds a 3-D grid, but dim=2 was given"):
        read_plot3d(path, dim=2)


def test_empty_binary_like_file(tmp_path):
    with pytest.raises(ValueError, match=r"grid\.xyz' is empty"):
        read_plot3d(write_bytes(tmp_path, b""))


def test_big_endian_binary_is_named(tmp_path):
    data = np.array([4, 1, 4], ">i4").tobytes()
    with pytest.raises(ValueError, match=r"looks like big-endian Fortran-unformatted binary"):
        read_plot3d(write_bytes(tmp_path, data))


def test_not_a_plot3d_file(tmp_path):
    path = write_bytes(tmp_path, b"\xff\xfe\x00garbage")
    with pytest.raises(ValueError, match=r"neither ASCII nor little-endian"):
        read_plot3d(path)


# ------------------------------------------------------------------------------------------
# argument errors
# ------------------------------------------------------------------------------------------


def test_write_argument_errors(tmp_path):
    path = tmp_path / "grid.xyz"
    blocks = make_blocks(2, 1)
    with pytest.raises(TypeError, match=r"blocks must be a non-empty list of arrays, got dict"):
        write_plot3d(path, {})
    with pytest.raises(ValueError, match=r"precision must be 'single' or 'double', got 'half'"):
        write_plot3d(path, blocks, precision="half")
    with pytest.raises(ValueError, match=r"blocks\[1\] is 3-D but blocks\[0\] is 2-D"):
        write_plot3d(path, blocks + make_blocks(3, 1))
    with pytest.raises(ValueError, match=r"iblank\[0\] must have shape \(4, 3\)"):
        write_plot3d(path, blocks, iblank=[np.zeros((3, 4), int)])
    with pytest.raises(ValueError, match=r"iblank must be a list of 1 integer arrays"):
        write_plot3d(path, blocks, iblank=np.zeros((4, 3), int))
    with pytest.raises(ValueError, match=r"blocks\[0\] holds non-finite coordinates"):
        write_plot3d(path, [np.full((2, 2, 2), np.nan)])
    with pytest.raises(ValueError, match=r"dim=2 needs nk == 1 and z == 0"):
        write_plot3d(path, make_blocks(3, 1), dim=2)
    with pytest.raises(ValueError, match=r"dim must be 2, 3 or None, got 4"):
        read_plot3d(path, dim=4)
