"""One-dimensional basis functions: B-spline (Eq. (5)) and Bernstein (Eq. (2))."""

from omffd._lazy import lazy_namespace

__all__, __getattr__, __dir__ = lazy_namespace(__name__, {
    "BSplineBasis": "omffd.basis.bspline",
    "BernsteinBasis": "omffd.basis.bernstein",
    "greville_abscissae": "omffd.basis.bspline",
    "open_uniform_knots": "omffd.basis.bspline",
})
