"""Real linear maps applied to complex arguments (complex-step derivative checks)."""

import numpy as np

__all__ = ["apply_real_linear"]


def apply_real_linear(fun, x):
    """Apply a real linear map ``fun`` to ``x``, which may be complex (complex step).

    The engine's products (``Embedding.displacement``, ``Embedding.rmatvec``) work in real
    arithmetic. A real linear map commutes with taking real and imaginary parts, so
    ``fun(x) = fun(Re x) + i fun(Im x)`` holds exactly and complex-step derivative checks see
    the true derivative.

    Parameters
    ----------
    fun : callable
        Real linear map, ``(..., k) ndarray -> ndarray``.
    x : ndarray
        Argument, real or complex.

    Returns
    -------
    ndarray
        ``fun(x)``, complex if ``x`` is.

    Examples
    --------
    >>> apply_real_linear(lambda v: 2.0 * v, np.array([1.0 + 1e-30j]))
    array([2.+2.e-30j])
    """
    if np.iscomplexobj(x):
        return fun(np.ascontiguousarray(x.real)) + 1j * fun(np.ascontiguousarray(x.imag))
    return fun(x)

