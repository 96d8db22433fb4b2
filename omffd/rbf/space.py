r"""RBF centres as a deformation space: ``dx = b_rbf dP`` with ``b_rbf = A H`` (Eqs. (6)-(15)).

The displacement of a point ``x`` is interpolated from the displacements ``dP`` of ``n``
centres ``P_j`` (Eq. (6)),

.. math::

    f(x) = \sum_j \beta_j \phi_j(x) + \gamma_0 + \sum_k \gamma_k x_k,

with Wendland's C2 kernel ``phi_j(x) = phi(||x - P_j|| / R_j)`` (Eq. (7)). The coefficients
``a = (gamma; beta)`` solve the interpolation conditions at the centres together with the
side conditions ``sum_j beta_j = 0``, ``sum_j beta_j P_jk = 0`` (Eqs. (8)-(10)),

.. math::

    C a = \begin{pmatrix} 0 \\ \Delta P \end{pmatrix}, \qquad
    C = \begin{pmatrix} 0 & \bar P \\ \bar P^T & M \end{pmatrix}
    \quad \text{(Eqs. (11), (12))},

with ``Pbar = (1; P^T)`` of shape (dim + 1, n) and ``M_ij = phi_j(P_i)``. So ``a = H dP`` with
``H`` the last ``n`` columns of ``C^{-1}`` -- the block form of Eq. (13), which holds for a
non-symmetric ``M`` too. A point's row ``A(x) = (1, x, phi_1(x), ..., phi_n(x))`` (Eq. (14))
gives ``dx = A H dP = b_rbf dP`` (Eq. (15)). Since the system is linear in the right-hand side,
``P + dP`` (Eq. (13)) and ``dP`` give the same ``b_rbf``; only ``dP`` is used.

With the polynomial term an affine field ``dP_j = c + G P_j`` is reproduced exactly
everywhere with ``beta = 0`` (rigid translations and rotations move no RBF coefficient), so
the rows of ``b_rbf`` sum to one. Without it (``polynomial=False``) ``H = M^{-1}`` and the
deformation vanishes outside the supports.
"""

import numpy as np
import scipy.linalg as sla
from scipy.spatial import cKDTree

from omffd._messages import plain
from omffd._properties import read_only
from omffd.rbf.evaluation import kernel_rows
from omffd.rbf.grams import rbf_gradient_grams
from omffd.rbf.kernel import (
    SUPPORT_VALUE,
    support_radii,
    wendland_c2,
    wendland_c2_derivative_over_t,
)
from omffd.space import Space, check_points

__all__ = ["RBFSpace"]

_OUTSIDE = ("fixed", "error")
_SUPPORTS = ("centre", "global")
_RESIDUAL_TOL = 1e-8


class RBFSpace(Space):
    """A set of RBF centres that embeds points and gives their blending ``b_rbf = A H``.

    It implements the deformation-space interface :class:`omffd.space.Space`, like
    :class:`omffd.Lattice`: :meth:`embed`, :meth:`locate`, :meth:`gradient_grams` (the elastic
    energy over mesh nodes, Eq. (36)), so that :class:`omffd.DirectManipulation` and
    :class:`omffd.EnergyDomain` work on it unchanged. It has no lattice faces and no box:
    :meth:`border_indices` (``freeze=``) and :meth:`quadrature` (``energy="box"``) raise a
    ``ValueError`` that says what to use instead.

    Parameters
    ----------
    centres : (n, dim) array_like
        Centre coordinates ``P`` (dim 2 or 3), pairwise distinct; copied.
    support : {"centre", "global"}, optional
        Support-radius rule of Sec. II.B (``phi = 0.2`` at the second-nearest centre, see
        :func:`omffd.rbf.kernel.support_radii`): one radius per centre (default ``"centre"``;
        ``M`` is then non-symmetric) or one global radius (the largest per-centre one).
    radius : float or (n,) array_like, optional
        Support radius ``R = 1 / alpha`` given directly (global, or one per centre), instead
        of the support rule: ``support`` and ``value`` may then not be given.
    polynomial : bool
        Include the linear polynomial term and its side conditions (Eqs. (6), (9)).
    value : float, optional
        Kernel value in (0, 1) at the second-nearest centre for the support rule (default
        0.2, the seed paper's).

    Attributes
    ----------
    control_points : (n, dim) ndarray
        The centres (read-only).
    radius : (n,) ndarray
        Support radius of each centre (read-only); ``alpha = 1 / radius``.
    H : (n_poly + n, n) ndarray
        Eq. (13): coefficients ``(gamma; beta) = H dP``; ``n_poly = dim + 1`` rows of
        ``gamma`` (constant, then ``x_1 .. x_dim``) if ``polynomial`` else 0 (read-only).
    polynomial : bool
        Whether the polynomial term is on.
    support : str
        ``"centre"``, ``"global"`` or ``"radius"`` (given directly).

    All of them are read-only properties.

    Examples
    --------
    >>> import numpy as np
    >>> g = np.linspace(0.0, 1.0, 4)
    >>> rbf = RBFSpace(np.stack(np.meshgrid(g, g), -1).reshape(-1, 2))
    >>> emb = rbf.embed([[0.5, 0.5], [3.0, 0.0]])
    >>> np.allclose(emb.displacement(np.tile([0.1, -0.2], (16, 1))), [0.1, -0.2])
    True
    """

    def __init__(self, centres, *, support=None, radius=None, polynomial=True, value=None):
        try:
            c = np.array(centres, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"centres must be a numeric (n, 2) or (n, 3) array, got "
                            f"{type(centres).__name__}") from None
        if c.ndim != 2 or c.shape[1] not in (2, 3) or c.shape[0] < 1:
            raise ValueError(f"centres must have shape (n, 2) or (n, 3) with n >= 1, got "
                             f"{np.shape(centres)}")
        if not np.all(np.isfinite(c)):
            bad = np.flatnonzero(~np.all(np.isfinite(c), axis=1))
            raise ValueError(f"centres must be finite; centres {bad[:10].tolist()} are not")
        if not isinstance(polynomial, (bool, np.bool_)):
            raise TypeError(f"polynomial must be a bool, got {type(polynomial).__name__}")
        if radius is not None and (support is not None or value is not None):
            rule = "support" if support is not None else "value"
            raise ValueError(f"radius and {rule}: a given radius replaces the support rule "
                             f"that {rule} sets (it would be ignored): pass one of them")
        support = "centre" if support is None else support
        value = SUPPORT_VALUE if value is None else value
        if not isinstance(support, str) or support not in _SUPPORTS:
            raise ValueError(f"support must be one of {_SUPPORTS}, got {plain(support)}")
        self._polynomial = bool(polynomial)
        self._n, self._dim = c.shape
        self._n_poly = self._dim + 1 if self._polynomial else 0
        c.setflags(write=False)
        self._cp = c
        lo, hi = c.min(axis=0), c.max(axis=0)
        self._size = float(np.linalg.norm(hi - lo))
        self._check_distinct()
        if self._polynomial:
            self._check_polynomial()
        self._radius = self._radii(support, radius, value)
        self._radius.setflags(write=False)
        self._support = "radius" if radius is not None else support
        self._h = self._solve_h()
        self._h.setflags(write=False)

    control_points = read_only("_cp", "The centres, (n, dim) (read-only ndarray).")
    n = read_only("_n", "Number of centres.")
    dim = read_only("_dim", "Spatial dimension, 2 or 3.")
    size = read_only("_size", "Diameter of the centres' bounding box (a length scale).")
    polynomial = read_only("_polynomial", "Whether the linear polynomial term is on.")
    n_poly = read_only("_n_poly", "Rows of ``gamma`` in :attr:`H`: ``dim + 1`` with the "
                                  "polynomial term, else 0.")
    radius = read_only("_radius", "Support radius of each centre, (n,) (read-only ndarray).")
    support = read_only("_support", 'The support rule: ``"centre"``, ``"global"`` or '
                                    '``"radius"``.')
    H = read_only("_h", "Eq. (13): ``(gamma; beta) = H dP``, (n_poly + n, n) (read-only).")

    # ------------------------------------------------------------------ set-up
    def _check_distinct(self):
        if self.n < 2:
            return
        tol = 1e-12 * self.size
        pairs = cKDTree(self.control_points).query_pairs(tol, output_type="ndarray")
        if pairs.size:
            i, j = sorted(int(x) for x in pairs[np.argmin(pairs.min(axis=1))])
            raise ValueError(f"centres {i} and {j} coincide (closer than {tol:.1e})")

    def _check_polynomial(self):
        need = self.dim + 2
        if self.n < need:
            raise ValueError(f"centres: the polynomial term needs at least dim + 2 = {need} "
                             f"centres, got {self.n}")
        pbar = np.hstack([np.ones((self.n, 1)), self.control_points - self.control_points[0]])
        sv = np.linalg.svd(pbar, compute_uv=False)
        if sv[-1] <= 1e-10 * sv[0] * max(self.size, 1e-300):
            kind = "a line" if self.dim == 2 else "a plane"
            raise ValueError(f"centres all lie on {kind}: the polynomial term is "
                             "undetermined (use polynomial=False or spread the centres)")

    def _radii(self, support, radius, value):
        if radius is None:
            return support_radii(self.control_points, value, support)
        if isinstance(radius, (bool, np.bool_, str, bytes)):
            raise TypeError(f"radius must be a float or {self.n} floats, got {plain(radius)}")
        try:
            r = np.array(radius, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"radius must be a float or {self.n} floats, got {plain(radius)}"
                            ) from None
        if r.ndim == 0:
            r = np.full(self.n, float(r))
        if r.shape != (self.n,):
            raise ValueError(f"radius must be a float or have shape ({self.n},), got "
                             f"{np.shape(radius)}")
        if not np.all(np.isfinite(r)) or np.any(r <= 0):
            raise ValueError(f"radius must be positive and finite, got min {plain(np.min(r))}")
        return r

    def _solve_h(self):
        """``H`` of Eq. (13): the last ``n`` columns of ``C^{-1}`` (Eqs. (10)-(12))."""
        n, p = self.n, self.n_poly
        rows = kernel_rows(self.control_points, self.radius, self.control_points,
                           wendland_c2)
        m = rows.unsorted(rows.values).toarray()  # M_ij = phi_j(P_i)
        cmat = np.zeros((p + n, p + n))
        cmat[p:, p:] = m
        if p:
            pbar = np.vstack([np.ones(n), self.control_points.T])
            cmat[:p, p:] = pbar
            cmat[p:, :p] = pbar.T
        rhs = np.zeros((p + n, n))
        rhs[p:] = np.eye(n)
        try:
            h = sla.lu_solve(sla.lu_factor(cmat, check_finite=False), rhs, check_finite=False)
        except (np.linalg.LinAlgError, ValueError) as exc:  # pragma: no cover - exact zero
            raise ValueError(f"centres: the interpolation matrix C (Eq. (12)) is singular "
                             f"({exc})") from None
        resid = np.abs(cmat @ h - rhs).max() if np.all(np.isfinite(h)) else np.inf
        if not resid <= _RESIDUAL_TOL:
            raise ValueError(f"centres: the interpolation matrix C (Eq. (12)) is singular or "
                             f"ill-conditioned (residual {resid:.1e}); change radius/support")
        return h

    # ------------------------------------------------------------------ points
    def kernel(self, points, grad=False):
        """Sparse kernel rows ``phi_j(x_i)`` (and gradients) at points, in bin order.

        Parameters
        ----------
        points : (N, dim) ndarray
            Validated points.
        grad : bool
            Also the gradients ``d phi_j / d x_k``.

        Returns
        -------
        omffd.rbf.evaluation.KernelRows
        """
        return kernel_rows(self.control_points, self.radius, points, wendland_c2,
                           wendland_c2_derivative_over_t, grad=grad)

    def _inside(self, npts, rows, outside):
        if self.polynomial:
            return np.ones(npts, dtype=bool)
        inside = np.zeros(npts, dtype=bool)
        if npts:
            inside[rows.order] = np.diff(rows.values.indptr) > 0
        if outside == "error" and not np.all(inside):
            bad = np.flatnonzero(~inside)
            raise ValueError(f"{bad.size} of {inside.size} points lie outside the support of "
                             f"every centre (outside='error'); first indices: "
                             f"{bad[:10].tolist()}")
        return inside

    def _check_outside(self, outside):
        if not isinstance(outside, str) or outside not in _OUTSIDE:
            raise ValueError(f"outside must be one of {_OUTSIDE}, got {plain(outside)}")

    def locate(self, points, outside="fixed"):
        """Validate points and tell which are deformed (the ``Lattice.locate`` interface).

        Parameters
        ----------
        points : (N, dim) array_like
            Points.
        outside : {"fixed", "error"}
            Policy for points outside every support when ``polynomial=False`` (with the
            polynomial term every point is inside: the affine part reaches everywhere).

        Returns
        -------
        points : (N, dim) ndarray
            A validated copy.
        params : (N, dim) ndarray
            The same coordinates (an RBF space has no parametric coordinates).
        inside : (N,) bool ndarray
            Points within the support of at least one centre (all with the polynomial term).
        """
        self._check_outside(outside)
        pts = check_points(points, self.dim)
        rows = None if self.polynomial else self.kernel(pts)
        return pts, pts.copy(), self._inside(pts.shape[0], rows, outside)

    def embed(self, points, outside="fixed"):
        """Embed points: their kernel rows ``A`` (Eq. (14)) for ``dx = A H dP`` (Eq. (15)).

        Parameters
        ----------
        points : (N, dim) array_like
            Points to deform (copied).
        outside : {"fixed", "error"}
            See :meth:`locate`.

        Returns
        -------
        omffd.rbf.embedding.RBFEmbedding
        """
        from omffd.rbf.embedding import RBFEmbedding

        self._check_outside(outside)
        pts = check_points(points, self.dim)
        rows = self.kernel(pts)
        inside = self._inside(pts.shape[0], rows, outside)
        return RBFEmbedding(self, pts, inside, rows)

    def coefficients(self, dP):
        """RBF coefficients ``(gamma, beta) = H dP`` of Eq. (13).

        Parameters
        ----------
        dP : (n, dim) array_like
            Centre displacements.

        Returns
        -------
        gamma : (n_poly, dim) ndarray
            Polynomial coefficients (constant row first); empty without the polynomial term.
        beta : (n, dim) ndarray
            Kernel coefficients.
        """
        dP = self.check_dp(dP)
        a = self.H @ dP
        return a[: self.n_poly], a[self.n_poly :]

    # ------------------------------------------------------------------ energy
    def gradient_grams(self, params, weights, method="auto"):
        """Weighted Gram of the blending gradients over integration points (Eqs. (36), (39)).

        With ``d b / d x_k = (d A / d x_k) H = D_k H_beta + 1 h_k`` (``D_k`` the sparse kernel
        gradients, ``h_k = H[1 + k]`` the row of ``gamma_k``),

        ``G_kl = H_beta^T (D_k^T W D_l) H_beta + H_beta^T s_k h_l + h_k^T s_l^T H_beta
        + (sum w) h_k^T h_l``, ``s_k = D_k^T w``,

        with the sparse products formed once per ``(k, l)``, ``k <= l``
        (:func:`omffd.rbf.grams.rbf_gradient_grams`).

        Parameters
        ----------
        params : (M, dim) array_like
            Integration points (physical coordinates, as from :meth:`locate`).
        weights : (M,) array_like
            Non-negative weights ``V_i E_i``.
        method : {"auto"}
            The one assembly method of an RBF space (sparse kernel gradients).

        Returns
        -------
        generator
            Of one ``(columns, gram)``: ``columns = arange(n)`` (every centre) and
            ``gram[a, k, b, l] = sum_i w_i d b_a / d x_k  d b_b / d x_l``, (n, dim, n, dim).
        """
        return rbf_gradient_grams(self, params, weights, method)

    def quadrature(self, order=None):
        """Not available: RBF centres have no box to integrate over (raises ValueError).

        Parameters
        ----------
        order : int, optional
            Ignored.

        Returns
        -------
        None
            Never returns.
        """
        raise ValueError("energy 'box' needs a lattice: RBF centres have no box to integrate "
                         "over; use EnergyDomain.points or EnergyDomain.mesh_nodes (Eq. (36))")

    def border_indices(self, faces="all"):
        """Not available: RBF centres have no lattice faces (raises ValueError).

        Parameters
        ----------
        faces : str or sequence of str
            Ignored.

        Returns
        -------
        None
            Never returns.
        """
        raise ValueError(f"freeze needs a lattice (faces {plain(faces)}): RBF centres have no "
                         "faces; "
                         "use fixed= with centre indices")

    def __repr__(self):
        """Return a short description."""
        r = self.radius
        return (f"RBFSpace(n={self.n}, dim={self.dim}, polynomial={self.polynomial}, "
                f"support={self.support!r}, radius {r.min():.3g}..{r.max():.3g})")

