"""Free-form deformation lattices: box and curvilinear control nets (Eqs. (1)-(5), (24)-(25))."""


import numpy as np

from omffd._properties import read_only
from omffd.lattice import control_net
from omffd.lattice.affine import check_orientation, detect_affine
from omffd.lattice.bases import as_damping, box_control_points, lattice_bases
from omffd.lattice.cells import cell_columns, cell_groups, cell_offsets
from omffd.lattice.embedding import Embedding
from omffd.lattice.evaluation import map_and_jacobian
from omffd.lattice.faces import face_indices
from omffd.lattice.grams import damped_shape_functions, lattice_gradient_grams
from omffd.lattice.inversion import RecentEmbeddings, locate_points
from omffd.lattice.quadrature import lattice_quadrature
from omffd.lattice.separable import SeparableMap
from omffd.space import Space

__all__ = ["Lattice"]

_OUTSIDE = ("fixed", "error")


class Lattice(Space):
    """A tensor-product FFD control lattice in 2-D or 3-D.

    The lattice maps parametric coordinates ``U = (s, t[, u])`` in the unit square or cube to
    physical space, ``x(U) = sum_i b_i(U) P_i`` (Eqs. (1), (3) and (4) of the seed paper),
    with B-spline (Eq. (5)) or Bernstein (Eq. (2)) blending functions. A displacement ``dP``
    of the control points moves an embedded point by ``b(U) dP``, damped by ``omega(U)`` if a
    :class:`~omffd.lattice.damping.Damping` is given (Eq. (35)). It is an
    :class:`omffd.space.Space`, and every attribute is a read-only property: build a new
    lattice to change one.

    Parameters
    ----------
    control_points : (n1, n2[, n3], dim) array_like
        The control net, ``dim`` = 2 or 3 equal to the number of lattice directions. Any
        non-inverted curvilinear net is accepted (e.g. a C-type box around an airfoil).
        The array is copied.
    degree : int or sequence of int, optional
        B-spline degree per direction (default 3, or ``n_d - 1`` if a direction has fewer
        points). For ``basis="bernstein"`` the degree is ``n_d - 1`` and may be omitted.
    basis : {"bspline", "bernstein"}
        Blending functions.
    knots : sequence of (n_d + p_d + 1,) array_like, optional
        B-spline knot vector per direction (default open uniform).
    damping : Damping or float, optional
        Damping towards the border; a float is the width of a :class:`Damping` on all sides.

    Examples
    --------
    >>> import omffd
    >>> lat = omffd.Lattice.box([0, 0], [1, 1], (5, 5), degree=2)
    >>> emb = lat.embed([[0.25, 0.5]])
    >>> dP = np.zeros((lat.n, 2))
    >>> emb.deform(dP)
    array([[0.25, 0.5 ]])
    """

    def __init__(self, control_points, degree=None, basis="bspline", knots=None, damping=None):
        cp = control_net.check_control_points(control_points)
        self._dim = cp.shape[-1]
        self._shape = tuple(int(s) for s in cp.shape[:-1])
        self._n = int(np.prod(self._shape))
        self._bases = lattice_bases(self._shape, degree, basis, knots)
        self._basis = basis
        self._damping = as_damping(damping, self._dim)
        cp.setflags(write=False)
        self._cp = cp
        self._flat = cp.reshape(-1, self._dim)
        self._offsets = cell_offsets(self._bases)
        self._affine = detect_affine(self._bases, self._flat)
        self._separable, self._recent = None, RecentEmbeddings()
        if self._affine is None:
            self._separable = SeparableMap.detect(self._bases, cp)
            check_orientation(self)

    control_points = read_only("_cp", "The original control net, (n1, n2[, n3], dim) "
                                      "(read-only ndarray).")
    shape = read_only("_shape", "Number of control points per direction (tuple of int).")
    n = read_only("_n", "Number of control points, numbered in C order over :attr:`shape`.")
    dim = read_only("_dim", "Spatial dimension, 2 or 3.")
    basis = read_only("_basis", '``"bspline"`` or ``"bernstein"``.')
    bases = read_only("_bases", "One 1-D basis per direction (tuple).")
    damping = read_only("_damping", "The damping towards the border (Eq. (35)), or None.")
    cell_offsets = read_only("_offsets", "Offsets of a cell's nonzero control points from its "
                                         "first one, (m, dim) (read-only int ndarray).")
    affine_map = read_only("_affine", "``(A, c)`` with ``x(U) = A U + c`` if the map is affine "
                                      "(read-only arrays), else None.")
    separable_map = read_only("_separable", "The :class:`~omffd.lattice.separable.SeparableMap`"
                                            " of a rectilinear net that is not affine, else None.")

    degree = property(lambda self: tuple(b.degree for b in self._bases),
                      doc="Polynomial degree per direction (tuple of int).")

    # ------------------------------------------------------------------ construction
    @classmethod
    def box(cls, lower, upper, shape, degree=None, basis="bspline", knots=None, damping=None):
        """Build an axis-aligned box lattice whose map is exactly affine.

        The control points are placed at the Greville abscissae of the knot vectors (uniform
        for Bernstein and for uniform periodic-like spacing inside, clustered towards the ends
        for open B-splines), so that ``x(U) = lower + U (upper - lower)`` holds exactly and
        :meth:`embed` is closed-form.

        Parameters
        ----------
        lower, upper : (dim,) array_like
            Opposite corners, ``lower < upper`` componentwise; ``dim`` = 2 or 3.
        shape : int or (dim,) sequence of int
            Number of control points per direction.
        degree, basis, knots, damping
            As in :class:`Lattice`.

        Returns
        -------
        Lattice
        """
        cp = box_control_points(lower, upper, shape, degree, basis, knots)
        return cls(cp, degree=degree, basis=basis, knots=knots, damping=damping)

    # ------------------------------------------------------------------ evaluation
    is_affine = property(lambda self: self._affine is not None, doc="Whether the lattice map "
                         "is affine (a box), so that embedding is closed-form.")
    bounds = property(lambda self: (self._flat.min(axis=0), self._flat.max(axis=0)),
                      doc="Lower and upper corners of the control net's bounding box, two "
                          "(dim,) arrays.")

    def evaluate(self, params):
        """Evaluate the lattice map ``x(U) = sum_i b_i(U) P_i`` (Eq. (1)).

        Parameters
        ----------
        params : (N, dim) array_like
            Parametric coordinates.

        Returns
        -------
        (N, dim) ndarray
        """
        params = self._check_params(params)
        if self._affine is not None:
            a, c = self._affine
            return params @ a.T + c
        if self._separable is not None:
            return self._separable.evaluate(params)
        return self.map_and_jacobian(params, jacobian=False)[0]

    def jacobian(self, params):
        """Return the Jacobian ``dx/dU`` of the lattice map at ``params``.

        Parameters
        ----------
        params : (N, dim) array_like
            Parametric coordinates.

        Returns
        -------
        (N, dim, dim) ndarray
            ``[n, i, j] = dx_i / dU_j``.
        """
        params = self._check_params(params)
        if self._affine is not None:
            return np.broadcast_to(self._affine[0], (params.shape[0], self.dim, self.dim)).copy()
        if self._separable is not None:
            diag = self._separable.jacobian_diagonal(params)
            return diag[:, :, None] * np.eye(self.dim)
        return self.map_and_jacobian(params)[1]

    def map_and_jacobian(self, params, jacobian=True):
        """Evaluate ``x(U)`` and ``dx/dU`` together, by sum factorization per cell.

        Parameters
        ----------
        params : (N, dim) array_like
            Parametric coordinates (values outside [0, 1] use the end spans' polynomials).
        jacobian : bool
            Also return ``dx/dU``.

        Returns
        -------
        x : (N, dim) ndarray
        jac : (N, dim, dim) ndarray or None
        """
        return map_and_jacobian(self, self._check_params(params), jacobian)

    def shape_functions(self, params, grad=True, physical=True, index=True, damped=True):
        """Damped blending functions nonzero at ``params`` and their gradients.

        Parameters
        ----------
        params : (N, dim) array_like
            Parametric coordinates.
        grad : bool
            Also return gradients.
        physical : bool
            Gradients with respect to physical coordinates, ``db/dx = db/dU (dx/dU)^-1``
            (Eq. (25)); otherwise with respect to ``U``.
        index : bool
            Also return the global indices (otherwise ``idx`` is None).
        damped : bool
            Apply the lattice's damping (Eq. (35)); the energy of the physics-based method
            is that of the undamped lattice deformation.

        Returns
        -------
        idx : (N, m) int ndarray or None
            Global control point indices.
        values : (N, m) ndarray
            ``omega(U) b_i(U)``.
        grads : (N, m, dim) ndarray or None
            Gradients of ``values``.
        """
        return damped_shape_functions(self, self._check_params(params), grad, physical, index,
                                      damped)

    # ------------------------------------------------------------------ embedding
    def embed(self, points, outside="fixed", tol=1e-12):
        """Embed points: parametric coordinates and blending matrix.

        For an affine (box) lattice the parametric coordinates are closed-form; for a
        rectilinear net (:attr:`separable_map`) they come from a 1-D Newton inversion per
        direction; otherwise from a vectorized Newton inversion started from the nearest point
        of a coarse parametric sampling, converged to ``1e-13`` in parametric space.

        Parameters
        ----------
        points : (N, dim) array_like
            Points to embed (copied, never modified).
        outside : {"fixed", "error"}
            Policy for points outside the lattice: ``"fixed"`` keeps them in place (their
            blending rows are zero; :attr:`Embedding.n_outside` counts them), ``"error"``
            raises a ValueError listing the first offending indices. No point is ever
            clamped onto the lattice.
        tol : float
            Parametric tolerance for a point to count as on the border (inside).

        Returns
        -------
        Embedding
        """
        emb = Embedding(self, *self.locate(points, outside, tol), copy=False)
        if self._affine is None:  # a locate of the same points reuses the inversion
            self._recent.add(emb, tol)
        return emb

    def locate(self, points, outside="fixed", tol=1e-12):
        """Parametric coordinates of points, without building the blending matrix.

        Parameters
        ----------
        points : (N, dim) array_like
            Points (copied, never modified).
        outside : {"fixed", "error"}
            As in :meth:`embed`.
        tol : float
            As in :meth:`embed`.

        Returns
        -------
        points, params, inside : ndarray
            A validated copy of the points, (N, dim); their parametric coordinates, (N, dim),
            clipped onto [0, 1] only within ``tol``, NaN where the inversion did not
            converge; (N,) bool.
        """
        return locate_points(self, points, outside, tol, self._recent)

    def cell_groups(self, params, values=False):
        """Group parametric points by knot-span cell.

        The grouping of a live embedding whose inside points have exactly these coordinates
        (the mesh nodes embedded, then given as the energy's integration points) is reused.

        Parameters
        ----------
        params : (M, dim) ndarray
            Parametric coordinates in [0, 1].
        values : bool
            Also return the undamped 1-D basis values of the sorted points that such an
            embedding keeps, a list of ``(p_d + 1, M)`` arrays (None if there is none).

        Returns
        -------
        order, starts, first : ndarray
            See :func:`omffd.lattice.cells.cell_groups`.
        values : list of ndarray or None
            With ``values`` only.
        """
        kept = self._recent.grouping(params)
        if kept is None:
            kept = cell_groups(self, params) + (None,)
        return kept if values else kept[:3]

    def cell_gradients(self, params):
        """Undamped physical blending gradients at points, grouped by knot-span cell.

        See :meth:`omffd.space.Space.cell_gradients`.

        Parameters
        ----------
        params : (M, dim) array_like
            Parametric coordinates.

        Returns
        -------
        order, starts, index, grads : ndarray
            As :meth:`omffd.space.Space.cell_gradients` describes.
        """
        order, starts, _ = self.cell_groups(params)
        index, _, grads = self.shape_functions(np.asarray(params)[order], grad=True,
                                               index=True, damped=False)
        return order, starts, index, grads

    def cell_columns(self, first):
        """Global indices of the ``m`` control points of cells given by their ``first``.

        Parameters
        ----------
        first : (G, dim) int array_like
            First nonzero function per direction of each cell (as from :meth:`cell_groups`).

        Returns
        -------
        (G, m) int ndarray
        """
        return cell_columns(self, first)

    def quadrature(self, order=None):
        """Gauss quadrature over the lattice, per knot-span cell (for Eq. (34)).

        Parameters
        ----------
        order : int, optional
            Gauss points per direction per cell (default ``degree + 1``, exact for the
            box-lattice stiffness).

        Returns
        -------
        params : (M, dim) ndarray
            Parametric quadrature points.
        weights : (M,) ndarray
            Physical volume (area) weights, ``w_gauss |det dx/dU|``.
        """
        return lattice_quadrature(self, order)

    def gradient_grams(self, params, weights, method="auto"):
        """Gram blocks of the physical blending gradients, one per knot-span cell (Eq. (39)).

        Parameters
        ----------
        params : (M, dim) ndarray
            Parametric integration points.
        weights : (M,) ndarray
            Non-negative weights.
        method : {"auto", "moments", "direct"}
            Exact Bernstein moments (degree <= 5) or direct products; ``"auto"``: the
            moments on affine and separable lattices, the direct products otherwise.

        Returns
        -------
        generator
            Of ``(columns, gram)``: see :func:`omffd.lattice.grams.lattice_gradient_grams`.
        """
        return lattice_gradient_grams(self, params, weights, method)

    # ------------------------------------------------------------------ topology
    def border_indices(self, faces="all"):
        """Return the indices of the control points on lattice faces.

        Parameters
        ----------
        faces : "all", str or sequence of str
            Faces named by lattice direction and side: ``"i-"``, ``"i+"``, ``"j-"``,
            ``"j+"`` and, in 3-D, ``"k-"``, ``"k+"``.

        Returns
        -------
        (k,) int ndarray
            Sorted control point indices (C order over :attr:`shape`).
        """
        return face_indices(self._shape, faces)

    size = property(lambda self: float(np.linalg.norm(np.subtract(*self.bounds[::-1]))),
                    doc="Diameter of the control net's bounding box (a length scale, float).")

    def _check_params(self, params):
        return control_net.check_params(params, self.dim)

    def __repr__(self):
        """Return a short description."""
        kind = "box" if self.is_affine else "curvilinear"
        return (f"Lattice({kind}, shape={self.shape}, basis={self.basis!r}, "
                f"degree={self.degree}, damping={self._damping!r})")

