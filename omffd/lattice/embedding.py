"""Points embedded in a lattice, with their blending matrix (Eq. (3))."""

import numpy as np
import scipy.sparse as sp

from omffd._parallel import parallel, workers
from omffd._properties import read_only_sparse
from omffd.embedding import BaseEmbedding
from omffd.lattice.evaluation import cell_pieces, outer

__all__ = ["Embedding"]

_GATHER_CHUNK = 131072  # points per gather in the few-points-per-cell products
_LEAD_ENTRIES = 1 << 17  # entries of one piece's lead product (1 MB: stays in cache)
_SERIAL_NNZ = 1 << 19  # CSR products below this many entries run on one thread
_BALANCED_NNZ = 1 << 22  # above this many entries, two row blocks a thread balance the load
_FILL_PIECE = 65536  # points whose 1-D factors are evaluated together
_DENSE_CELL = 128  # above this many control points a cell, the factored products are faster


class Embedding(BaseEmbedding):
    """Points embedded in a lattice: parametric coordinates and blending matrix ``b``.

    The points inside one knot-span cell share the same ``m`` nonzero control points, and
    their blending values are tensor products of 1-D factors (Eq. (3)). The embedding keeps
    ``b`` in one of two forms, chosen when it is built:

    - **assembled** (``storage == "csr"``): the scipy CSR matrix, when it takes at most
      :attr:`csr_budget` bytes (256 MiB by default, about 350 000 points of a tricubic 3-D
      lattice or 1.4 million of a bicubic 2-D one) and a cell holds at most 128 control
      points. ``b dP`` and ``b^T v`` are then sparse products on two threads -- the fastest
      form for the point sets of an optimization loop;
    - **factored** (``storage == "factored"``) otherwise: only the 1-D factors are
      kept (``d (p + 1)`` numbers per point instead of ``(p + 1)^d``), grouped by cell, and
      the products are sum-factorized per cell: one matrix product of the tensor product of
      the first ``d - 1`` factors with the cell's control points, then a contraction with the
      last factor. For a Bernstein (Bézier) lattice, whose one cell holds every control point,
      this is a GEMM with ``K = (p + 1)^(d - 1)`` instead of ``(p + 1)^d`` values a point,
      5 to 10 times faster than a CSR product at every size.

    Change the budget for the embeddings built afterwards with ``Embedding.csr_budget = nbytes``
    (0: always factored), or assemble one embedding with :meth:`assemble`; reading
    :attr:`blending` also assembles (and keeps) the matrix.

    Build it with :meth:`omffd.Lattice.embed`, not directly.

    Parameters
    ----------
    space : Lattice
        The space that embeds the points.
    points : (N, dim) ndarray
        Original coordinates (kept as a read-only copy).
    params : (N, dim) ndarray
        Parametric coordinates (NaN where unknown).
    inside : (N,) bool ndarray
        Which points are embedded; the others do not move.
    copy : bool
        Copy the arrays (False only for arrays the caller gives away).

    Attributes
    ----------
    points, params, inside : ndarray
        As above (read-only).
    n_outside : int
        Number of points that are not embedded and stay fixed.
    csr_budget : int
        Class attribute: largest assembled blending matrix, in bytes, kept at construction.

    Examples
    --------
    >>> import omffd
    >>> lat = omffd.Lattice.box([0, 0], [1, 1], (4, 4), degree=2)
    >>> emb = lat.embed([[0.25, 0.5], [0.75, 0.1]])
    >>> emb.storage, emb.blending.shape
    ('csr', (2, 16))
    >>> dP = np.zeros((lat.n, 2))
    >>> dP[:, 1] = 0.1  # a uniform shift moves every embedded point by it
    >>> np.allclose(emb.deform(dP), [[0.25, 0.6], [0.75, 0.2]])
    True
    """

    csr_budget = 256 * 2**20

    def __init__(self, space, points, params, inside, copy=True):
        super().__init__(space, points, params, inside, copy=copy)
        self._build_blocks()
        self._csr = None
        self._csr_blocks = None
        if self.csr_nbytes <= self.csr_budget and self._cols.shape[1] <= _DENSE_CELL:
            self.assemble()

    # ------------------------------------------------------------------ storage
    @property
    def blending_nnz(self):
        """Number of nonzero entries of the blending matrix (without building it)."""
        return int(self._rows.size * self._cols.shape[1])

    def _index_dtype(self):
        big = max(self.blending_nnz, self.n_points, self.space.n)
        return np.dtype(np.int32 if big < 2**31 - 1 else np.int64)

    @property
    def csr_nbytes(self):
        """Bytes the assembled CSR blending matrix takes (int32 indices where they fit)."""
        isize = self._index_dtype().itemsize
        return self.blending_nnz * (8 + isize) + (self.n_points + 1) * isize

    @property
    def storage(self):
        """How ``b`` is kept: ``"csr"`` (assembled) or ``"factored"`` (1-D factors)."""
        return "factored" if self._csr is None else "csr"

    def assemble(self):
        """Assemble the CSR blending matrix and use it for the products from now on.

        Returns
        -------
        scipy.sparse.csr_matrix
            :attr:`blending`, shape (N, n), :attr:`csr_nbytes` bytes.
        """
        if self._csr is None:
            self._csr = read_only_sparse(self._build_csr())
            self._csr_blocks = self._row_blocks(self._csr)
        return self._csr

    @property
    def blending(self):
        """The blending matrix ``b`` as scipy CSR, shape (N, n) (assembled on first use).

        Built directly in CSR form, in the row order of the points, with int32 indices
        where they fit; the column indices of every row are sorted. Once built it is kept
        and the products use it (see :meth:`assemble`).
        """
        return self.assemble()

    def _build_blocks(self):
        space = self.space
        if self.n_outside == 0:
            rows, par = None, self.params
        else:
            rows = np.flatnonzero(self.inside)
            par = self.params[rows]
        order, starts, first = space.cell_groups(par)
        rows, par = (order if rows is None else rows[order]), par[order]
        self._rows = rows
        self._starts = starts
        self._first = first
        m = int(np.prod([b.width for b in space.bases]))
        self._cols = (space.cell_columns(first) if first.shape[0]
                      else np.zeros((0, m), dtype=np.intp))
        # the blending values are tensor products: keep the 1-D factors only (d (p + 1)
        # numbers per point instead of (p + 1)^d), with the damping folded into the first;
        # stored function-major, (p + 1, N), so that products over points run along rows
        factors = [np.empty((b.width, rows.size)) for b in space.bases]

        def fill(piece):  # the points of a cell share their knot spans
            c, sl = piece
            for d, b in enumerate(space.bases):
                factors[d][:, sl] = b.evaluate_in_span(par[sl, d], int(first[c, d])).T
            if space.damping is not None:
                factors[0][:, sl] *= space.damping(par[sl])[0]

        # pieces of cells: a Bernstein lattice's single cell is split over the threads too
        parallel(fill, cell_pieces(starts, _FILL_PIECE))
        self._factors = factors
        for a in (rows, starts, first, *factors):  # shared by cell_grouping: read-only
            a.setflags(write=False)

    def _build_csr(self):
        """Build the CSR matrix directly, in row order (no COO detour)."""
        m = self._cols.shape[1]
        itype = self._index_dtype()
        npts, nin = self.n_points, self._rows.size
        indptr = np.empty(npts + 1, dtype=itype)
        indptr[0] = 0
        np.cumsum(self.inside, out=indptr[1:])
        indptr *= m
        # the sorted point of every data row (rows in point order, outside points skipped)
        if self.n_outside == 0:
            where = self._rows
        else:
            where = (np.cumsum(self.inside) - 1)[self._rows]
        sorted_of_row = np.empty(nin, dtype=np.intp)
        sorted_of_row[where] = np.arange(nin)
        cell = np.repeat(np.arange(self._cols.shape[0], dtype=np.intp), np.diff(self._starts))
        cols = self._cols.astype(itype, copy=False)
        data = np.empty((nin, m))
        indices = np.empty((nin, m), dtype=itype)
        step = max(256, _LEAD_ENTRIES // m)

        def chunk(start):  # written in row order: no temporary, no scattered writes
            sl = slice(start, min(start + step, nin))
            s = sorted_of_row[sl]
            outer([f[:, s].T for f in self._factors], out=data[sl])
            np.take(cols, cell[s], axis=0, out=indices[sl])

        parallel(chunk, range(0, nin, step), blas=False)
        csr = sp.csr_matrix((data.reshape(-1), indices.reshape(-1), indptr),
                            shape=self.shape, copy=False)
        csr.has_sorted_indices = True  # a cell's columns are increasing (C order)
        return csr

    def _row_blocks(self, csr):
        """Row blocks ``(r0, r1, block, block^T)`` of ``csr`` sharing its arrays, equal nnz."""
        if csr.nnz < _SERIAL_NNZ or workers() < 2:
            bounds = np.array([0, csr.shape[0]])
        else:
            # a few more blocks than threads balance a busy machine; below _BALANCED_NNZ the
            # cost of a block (its dispatch, its part of the reverse sum) outweighs that
            nblk = workers() * (2 if csr.nnz >= _BALANCED_NNZ else 1)
            cuts = np.searchsorted(csr.indptr, np.linspace(0, csr.nnz, nblk + 1)[1:-1])
            bounds = np.unique(np.r_[0, cuts, csr.shape[0]])
        out = []
        for r0, r1 in zip(bounds[:-1].tolist(), bounds[1:].tolist()):
            a, b = int(csr.indptr[r0]), int(csr.indptr[r1])
            arrays = (csr.data[a:b], csr.indices[a:b],
                      csr.indptr[r0 : r1 + 1] - csr.indptr.dtype.type(a))
            # views set as attributes: scipy's constructors (and .T) copy a view of a larger
            # array, which would double the memory on every product
            out.append((r0, r1, _sharing(sp.csr_matrix, (r1 - r0, csr.shape[1]), arrays),
                        _sharing(sp.csc_matrix, (csr.shape[1], r1 - r0), arrays)))
        return out

    @property
    def cell_grouping(self):
        """``(rows, starts, first, factors)``: the inside points sorted by knot-span cell.

        ``rows`` the sorted points' indices, ``starts`` and ``first`` as in
        :func:`omffd.lattice.cells.cell_groups`, ``factors`` their 1-D blending values,
        ``(p_d + 1, M)`` per direction (the first damped if the lattice is). Read-only use.
        """
        return self._rows, self._starts, self._first, self._factors

    # ------------------------------------------------------------------ factored form
    def _values(self, sl):
        """Full blending values of the sorted points ``sl``, shape (len, m)."""
        return outer([f[:, sl].T for f in self._factors])

    def _lead(self, sl):
        """Tensor product of all factors but the last, function-major: (m / w_last, len)."""
        lead = self._factors[0][:, sl]
        for f in self._factors[1:-1]:
            lead = (lead[:, None, :] * f[None, :, sl]).reshape(-1, lead.shape[1])
        return lead

    def _few_points_per_cell(self):
        return self._cols.shape[0] * 32 > self._rows.size

    def _pieces(self):
        """(cell, slice) pairs covering the sorted points, a lead product of ~1 MB each."""
        lead = self._cols.shape[1] // self.space.bases[-1].width
        size = max(256, _LEAD_ENTRIES // lead)
        out = []
        for c in range(self._cols.shape[0]):
            for s in range(self._starts[c], self._starts[c + 1], size):
                out.append((c, slice(s, min(s + size, self._starts[c + 1]))))
        return out

    def _point_cols(self, sl):
        """Global columns of the sorted points in ``sl``, shape (len, m)."""
        block = np.searchsorted(self._starts, np.arange(self._rows.size)[sl], side="right") - 1
        return self._cols[block]

    # ------------------------------------------------------------------ products
    def _displacement(self, dP):
        k = dP.shape[1]
        if self._rows.size == 0:
            return np.zeros((self.n_points, k))
        if self._csr_blocks is not None:
            return self._csr_displacement(dP)
        out = (np.empty if self.n_outside == 0 else np.zeros)((self.n_points, k))
        rows = self._rows
        if self._few_points_per_cell():
            for s in range(0, rows.size, _GATHER_CHUNK):
                sl = slice(s, s + _GATHER_CHUNK)
                cols = self._point_cols(sl)
                out[rows[sl]] = np.einsum("nm,nmd->nd", self._values(sl), dP[cols])
            return out
        space = self.space
        grid = dP.reshape(space.shape + (k,))
        widths = [b.width for b in space.bases]
        last = self._factors[-1]

        def cell(piece):
            c, sl = piece
            f = self._first[c]
            block = grid[tuple(slice(f[d], f[d] + widths[d]) for d in range(space.dim))]
            # sum factorization: one GEMM of the cell's control points with the lead
            # factors, (w k, m / w) @ (m / w, len), then the last direction point by point
            t = (block.reshape(-1, widths[-1] * k).T @ self._lead(sl))
            t = t.reshape(widths[-1], k, -1)
            t *= last[:, None, sl]
            out[rows[sl]] = t.sum(axis=0).T

        parallel(cell, self._pieces())
        return out

    def _csr_displacement(self, dP):
        blocks = self._csr_blocks
        if len(blocks) == 1:
            return blocks[0][2] @ dP
        out = np.empty((self.n_points, dP.shape[1]))

        def block(item):
            r0, r1, blk, _ = item
            out[r0:r1] = blk @ dP

        parallel(block, blocks, blas=False)
        return out

    def _rmatvec(self, v):
        k = v.shape[1]
        out = np.zeros((self.space.n, k))
        rows = self._rows
        if rows.size == 0:
            return out
        if self._csr_blocks is not None:
            return self._csr_rmatvec(v)
        if self._few_points_per_cell():
            for s in range(0, rows.size, _GATHER_CHUNK):
                sl = slice(s, s + _GATHER_CHUNK)
                cols = self._point_cols(sl)
                contrib = self._values(sl)[:, :, None] * v[rows[sl]][:, None, :]
                np.add.at(out, cols.ravel(), contrib.reshape(-1, k))
            return out
        m = self._cols.shape[1]
        pieces = self._pieces()
        parts = np.empty((len(pieces), m, k))
        last = self._factors[-1]

        def cell(j):
            _, sl = pieces[j]
            # b^T v = lead^T (last (x) v): a GEMM over the piece's points; the piece's rows
            # of v gathered as they are (no transposed copy of all of v: fresh memory the
            # first time, which this kind of VM is slow to touch)
            piece_v = np.ascontiguousarray(v.take(rows[sl], axis=0).T)  # (k, len)
            z = (last[:, None, sl] * piece_v[None]).reshape(-1, sl.stop - sl.start)
            parts[j] = (self._lead(sl) @ z.T).reshape(m, k)

        parallel(cell, range(len(pieces)))
        cells = np.array([c for c, _ in pieces], dtype=np.intp)
        first = np.flatnonzero(np.r_[True, cells[1:] != cells[:-1]])  # pieces of a cell
        sums = np.add.reduceat(parts, first, axis=0)
        np.add.at(out, self._cols[cells[first]].ravel(), sums.reshape(-1, k))
        return out

    def _csr_rmatvec(self, v):
        blocks = self._csr_blocks
        if len(blocks) == 1:
            return blocks[0][3] @ v
        parts = [None] * len(blocks)

        def block(j):
            r0, r1, _, blk_t = blocks[j]
            parts[j] = blk_t @ v[r0:r1]

        parallel(block, range(len(blocks)), blas=False)
        out = parts[0]
        for part in parts[1:]:
            out += part
        return out

    # ------------------------------------------------------------------ gradients
    def blending_gradient(self, physical=True):
        """Return the derivatives of the blending matrix, one CSR (N, n) per direction.

        Parameters
        ----------
        physical : bool
            ``db/dx`` (Eq. (25)) if True, else ``db/dU``.

        Returns
        -------
        list of scipy.sparse.csr_matrix
            ``dim`` matrices of shape (N, n), zero rows for the points outside.
        """
        rows = self._rows
        idx, _, grads = self.space.shape_functions(self.params[rows], grad=True,
                                                   physical=physical)
        m = idx.shape[1]
        return [
            sp.csr_matrix((grads[:, :, d].ravel(), (np.repeat(rows, m), idx.ravel())),
                          shape=self.shape)
            for d in range(self.space.dim)
        ]

    def __repr__(self):
        """Return a short description."""
        return (f"Embedding(N={self.n_points}, n={self.space.n}, "
                f"outside={self.n_outside}, cells={self._cols.shape[0]}, "
                f"storage={self.storage!r})")


def _sharing(kind, shape, arrays):
    """Return a CSR/CSC matrix of ``shape`` on ``(data, indices, indptr)``, not copied."""
    out = kind(shape, dtype=float)
    out.data, out.indices, out.indptr = arrays
    out.has_sorted_indices = True  # a cell's columns are increasing (C order)
    return out
