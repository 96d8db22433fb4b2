"""Common machinery of the nonlinear geometric constraints (Sec. IV.F)."""

import numbers

import numpy as np
import scipy.sparse as sp

from omffd._linear import apply_real_linear
from omffd._messages import plain
from omffd._properties import FixedOptions, read_only

__all__ = ["GeometricConstraint"]


class GeometricConstraint:
    """A smooth scalar function of embedded points held at a target value.

    Subclasses define :meth:`_value`, :meth:`_grad_x` and :meth:`_hess_x` of the point
    coordinates; this base class embeds the points, chains through the blending matrix
    (``x = x0 + b dP``) and reports gradients and Hessians with respect to ``dP``.

    Parameters
    ----------
    points : (M, dim) array_like
        Points the function depends on (copied).
    target : float, optional
        Value to hold; default the original value (preservation).
    """

    name = "geometric constraint"

    def __init__(self, points, target=None):
        try:
            pts = np.array(points, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"{self.name}: points must be a numeric (M, 2) or (M, 3) array, got "
                            f"{type(points).__name__}") from None
        if pts.ndim != 2 or pts.shape[1] not in (2, 3):
            raise ValueError(f"{self.name}: points must have shape (M, 2) or (M, 3), got "
                             f"{np.shape(points)}")
        if not np.all(np.isfinite(pts)):
            raise ValueError(f"{self.name}: points must be finite")
        pts.setflags(write=False)
        self._points = pts
        if target is not None and (isinstance(target, (bool, np.bool_))
                                   or not isinstance(target, numbers.Real)):
            raise TypeError(f"{self.name}: target must be a real number or None, got "
                            f"{plain(target)}")
        if target is not None and not np.isfinite(target):
            raise ValueError(f"{self.name}: target must be finite, got {plain(target)}")
        self._target = None if target is None else float(target)

    points = read_only("_points", "The points the function depends on, (M, dim) (read-only).")
    target = read_only("_target", "The value to hold, or None for the original value.")

    def bind(self, space):
        """Embed the points in ``space``.

        Parameters
        ----------
        space : Space
            The deformation space.

        Returns
        -------
        BoundConstraint
        """
        if self.points.shape[1] != space.dim:
            raise ValueError(f"{self.name}: points have dimension {self.points.shape[1]}, the "
                             f"space has {space.dim}")
        emb = space.embed(self.points, outside="fixed")
        if emb.n_outside:
            bad = np.flatnonzero(~emb.inside)
            raise ValueError(f"{self.name}: {bad.size} points lie outside the space; first "
                             f"indices {bad[:10].tolist()}")
        return BoundConstraint(self, emb)


class BoundConstraint(FixedOptions):
    """A geometric constraint embedded in a space: value, gradient, Hessian in ``dP``.

    Parameters
    ----------
    constraint : GeometricConstraint
        The constraint.
    embedding : SpaceEmbedding
        Its points embedded in the space.
    """

    def __init__(self, constraint, embedding):
        self._constraint = constraint
        self._embedding = embedding
        self._name = constraint.name
        v0 = constraint._value(embedding.points)
        self._initial = float(v0)
        self._target = self._initial if constraint.target is None else constraint.target
        dim = embedding.space.dim
        self._b3 = sp.kron(embedding.blending, sp.identity(dim), format="csr")
        g0 = self._b3.T @ constraint._grad_x(embedding.points).ravel()
        self._scale = max(float(np.linalg.norm(g0)), abs(self._initial),
                         np.finfo(float).tiny)

    constraint = read_only("_constraint", "GeometricConstraint: The constraint.")
    embedding = read_only("_embedding", "SpaceEmbedding: Its points embedded in the space.")
    name = read_only("_name", "str: The constraint's name.")
    initial = read_only("_initial", "float: Its value on the undeformed geometry.")
    target = read_only("_target", "float: The value it is held at (the constraint's target, or "
                                  ":attr:`initial`).")
    scale = read_only("_scale", "float: Its scale, from the gradient norm and the initial value.")

    def deformed(self, dP):
        """Return the constraint's points moved by ``dP`` (complex if ``dP`` is: complex step).

        Parameters
        ----------
        dP : (n, dim) array_like
            Control point displacements, real or complex.

        Returns
        -------
        (M, dim) ndarray
        """
        dP = np.asarray(dP)
        if not np.iscomplexobj(dP):
            return self._embedding.deform(dP)
        return self._embedding.points + apply_real_linear(self._embedding.displacement, dP)

    def value(self, dP):
        """Constraint value at control displacement ``dP``.

        Parameters
        ----------
        dP : (n, dim) array_like
            Control point displacements (complex for a complex step).

        Returns
        -------
        float or complex
        """
        v = self._constraint._value(self.deformed(dP))
        return complex(v) if np.iscomplexobj(v) else float(v)

    def gradient(self, dP):
        """Gradient with respect to ``dP.ravel()``.

        Parameters
        ----------
        dP : (n, dim) array_like
            Control point displacements.

        Returns
        -------
        (n*dim,) ndarray
        """
        gx = self._constraint._grad_x(self.deformed(dP))
        return self._b3.T @ gx.ravel()

    def hessian(self, dP):
        """Hessian with respect to ``dP.ravel()``.

        Parameters
        ----------
        dP : (n, dim) array_like
            Control point displacements.

        Returns
        -------
        (n*dim, n*dim) ndarray
            Dense.
        """
        hx = self._constraint._hess_x(self.deformed(dP))
        return (self._b3.T @ (hx @ self._b3)).toarray()
