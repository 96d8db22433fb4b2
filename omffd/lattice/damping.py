"""Damping functions that fade a deformation out towards the lattice border (Eq. (35))."""

import numbers

import numpy as np

from omffd._messages import plain

__all__ = ["Damping"]

_SIDES = ("both", "lower", "upper")


def _smoothstep(t):
    """Quintic smoothstep ``t^3 (10 - 15 t + 6 t^2)`` and its derivative, C2 at 0 and 1."""
    t = np.clip(t, 0.0, 1.0)
    return t**3 * (10.0 - 15.0 * t + 6.0 * t * t), 30.0 * t * t * (1.0 - t) ** 2


class Damping:
    """C2-smooth damping ``omega(s) omega(t) omega(u)``: 1 inside, 0 on the border (Eq. (35)).

    Each damped parametric direction gets a factor that rises from 0 on the border to 1 at a
    distance ``width`` (in parametric units) with the quintic smoothstep, whose first and
    second derivatives vanish at both ends, and is 1 in between. Multiplying the blending
    vector by this factor lets rotations and translations of the pilots be used without
    freezing the border (Fig. 7 of the seed paper).

    Parameters
    ----------
    width : float or sequence of float
        Width of the transition band in parametric units, in (0, 0.5]; one value for all
        directions or one per direction.
    directions : sequence of int, optional
        Parametric directions to damp (default: all).
    sides : {"both", "lower", "upper"} or sequence of them, optional
        Which end(s) of each damped direction are damped (default "both"), e.g. to damp only
        towards the far field.

    Examples
    --------
    >>> damp = Damping(0.2)
    >>> omega, grad = damp([[0.5, 0.5], [0.0, 0.5], [0.1, 0.5]])
    >>> omega
    array([1. , 0. , 0.5])
    """

    def __init__(self, width=0.1, directions=None, sides="both"):
        if isinstance(width, (bool, np.bool_, str, bytes)):
            raise TypeError(f"width must be a float or a sequence of floats, got {plain(width)}")
        try:
            w = np.array(width, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"width must be a float or a sequence of floats, got {plain(width)}"
                            ) from None
        if w.ndim > 1 or w.size == 0 or not np.all(np.isfinite(w)):
            raise ValueError(f"width must be a finite float or a 1-D sequence, got {plain(width)}")
        if np.any(w <= 0) or np.any(w > 0.5):
            raise ValueError(f"width must be in (0, 0.5] (parametric units), got {plain(width)}")
        w.setflags(write=False)
        self._width = w
        if directions is not None:
            if isinstance(directions, (str, bytes)) or np.ndim(directions) != 1 or any(
                    isinstance(d, (bool, np.bool_)) or not isinstance(d, numbers.Integral)
                    for d in directions):
                raise TypeError(f"directions must be a sequence of ints (parametric "
                                f"directions), got {plain(directions)}")
            directions = tuple(int(d) for d in directions)
            if any(d < 0 for d in directions):
                raise ValueError(f"directions must be >= 0, got {plain(directions)}")
        self._directions = directions
        if isinstance(sides, str):
            if sides not in _SIDES:
                raise ValueError(f"sides must be one of {_SIDES}, got {plain(sides)}")
        elif not isinstance(sides, (list, tuple)) or any(
                not isinstance(x, str) or x not in _SIDES for x in sides):
            raise ValueError(f"sides must be one of {_SIDES} or a sequence of them, got "
                             f"{plain(sides)}")
        else:
            sides = tuple(sides)
        self._sides = sides

    @property
    def width(self):
        """Width of the transition band, one value or one per direction (read-only ndarray)."""
        return self._width

    @property
    def directions(self):
        """The damped parametric directions (tuple of int; None: all)."""
        return self._directions

    @property
    def sides(self):
        """The damped end(s) of each direction (str or tuple of str)."""
        return self._sides

    def check_dim(self, dim):
        """Check the damping against a ``dim``-dimensional lattice and resolve its settings.

        Parameters
        ----------
        dim : int
            Number of parametric directions.

        Returns
        -------
        directions : tuple of int
            The damped directions.
        width : (dim,) ndarray
            Width per direction.
        sides : tuple of str
            Damped side(s) per direction.
        """
        dirs = tuple(range(dim)) if self._directions is None else self._directions
        if any(d >= dim for d in dirs):
            raise ValueError(f"directions must be in 0..{dim - 1}, got {plain(self._directions)}")
        w = self._width
        width = np.broadcast_to(w, (dim,)) if w.ndim == 0 else w
        if width.size != dim:
            raise ValueError(f"width must have {dim} entries (one per direction), got {width.size}")
        sides = (self._sides,) * dim if isinstance(self._sides, str) else self._sides
        if len(sides) != dim:
            raise ValueError(f"sides must have {dim} entries (one per direction), got {len(sides)}")
        return dirs, width, sides

    def __call__(self, params):
        """Evaluate the damping factor and its parametric gradient.

        Parameters
        ----------
        params : (N, dim) array_like
            Parametric coordinates in [0, 1].

        Returns
        -------
        omega : (N,) ndarray
            Damping factor in [0, 1].
        grad : (N, dim) ndarray
            d omega / d U.
        """
        params = np.atleast_2d(np.asarray(params, dtype=float))
        npt, dim = params.shape
        dirs, width, sides = self.check_dim(dim)
        factors = np.ones((npt, dim))
        derivs = np.zeros((npt, dim))
        for d in dirs:
            s = params[:, d]
            f = np.ones(npt)
            df = np.zeros(npt)
            if sides[d] in ("both", "lower"):
                v, dv = _smoothstep(s / width[d])
                f, df = f * v, df * v + f * dv / width[d]
            if sides[d] in ("both", "upper"):
                v, dv = _smoothstep((1.0 - s) / width[d])
                f, df = f * v, df * v - f * dv / width[d]
            factors[:, d] = f
            derivs[:, d] = df
        omega = factors.prod(axis=1)
        grad = np.empty((npt, dim))
        for d in range(dim):
            others = np.delete(factors, d, axis=1).prod(axis=1)
            grad[:, d] = derivs[:, d] * others
        return omega, grad

    def __repr__(self):
        """Return a readable description."""
        return (
            f"Damping(width={self._width.tolist()!r}, directions={self._directions!r}, "
            f"sides={self._sides!r})"
        )
