"""Acquisition functions: expected improvement and probability of feasibility (kriging).

The kriging model predicts at ``x`` a Gaussian of mean ``mu`` and standard deviation ``s``.
With ``z = (f_min - mu) / s`` the expected improvement over the best sample ``f_min`` is
(Jones, Schonlau and Welch, 1998)

    EI = s * h(z),   h(z) = z * Phi(z) + phi(z),

which is the second objective (maximized) of the infill search of Sec. V.A of the seed paper.
EI underflows to 0 in most of the design space, so the infill search maximizes ``log EI``,
computed here without cancellation for any ``z`` (the formulation of Ament et al., 2023).
"""

import numpy as np
from scipy.special import erfcx, log_ndtr, ndtr

__all__ = [
    "expected_improvement",
    "log1mexp",
    "log_expected_improvement",
    "log_expected_improvement_gradient",
    "log_probability_of_feasibility",
    "log_probability_of_feasibility_gradient",
    "probability_of_feasibility",
]

_LOG_2PI_HALF = 0.5 * np.log(2.0 * np.pi)
_LOG_PI_2_HALF = 0.5 * np.log(np.pi / 2.0)
_Z_ASYMPTOTIC = -1e3  # below: the asymptotic series of h, exact to 105 / z^6 (relative)


def log1mexp(a):
    """Return ``log(1 - exp(a))`` for ``a < 0`` without cancellation (Maechler, 2012).

    Parameters
    ----------
    a : array_like
        Negative values (``-inf`` gives 0).

    Returns
    -------
    ndarray
        ``log(1 - exp(a))``.

    Examples
    --------
    >>> float(log1mexp(-1e-20))  # log(1e-20)
    -46.051701859880914
    """
    a = np.asarray(a, dtype=float)
    with np.errstate(divide="ignore"):  # both branches are evaluated; each is used where exact
        return np.where(a > -np.log(2.0), np.log(-np.expm1(a)), np.log1p(-np.exp(a)))


def _log_h(z):
    """Return ``log(z * Phi(z) + phi(z))`` for any real ``z``."""
    z = np.asarray(z, dtype=float)
    out = np.empty_like(z)
    mid = z > -1.0
    zm = z[mid]
    out[mid] = np.log(zm * ndtr(zm) + np.exp(-0.5 * zm**2 - _LOG_2PI_HALF))
    tail = (~mid) & (z > _Z_ASYMPTOTIC)
    zt = z[tail]
    out[tail] = (-0.5 * zt**2 - _LOG_2PI_HALF
                 + log1mexp(np.log(erfcx(-zt / np.sqrt(2.0)) * np.abs(zt)) + _LOG_PI_2_HALF))
    # h(z) = phi(z) / z^2 (1 - 3 / z^2 + 15 / z^4 - ...): the erfcx form rounds to log(1) here
    far = (~mid) & ~tail
    zf = z[far]
    with np.errstate(invalid="ignore", divide="ignore"):
        inv2 = 1.0 / zf**2
        out[far] = (-0.5 * zf**2 - _LOG_2PI_HALF - 2.0 * np.log(np.abs(zf))
                    + np.log1p(inv2 * (-3.0 + 15.0 * inv2)))
    return out


def _check(mean, std):
    mean = np.asarray(mean, dtype=float)
    std = np.asarray(std, dtype=float)
    if np.any(std < 0):
        raise ValueError("`std` must be non-negative.")
    return np.broadcast_arrays(mean, std)


def log_expected_improvement(mean, std, f_min):
    """Return ``log EI`` of a Gaussian prediction below the threshold `f_min` (minimization).

    Parameters
    ----------
    mean : array_like
        Predicted mean.
    std : array_like
        Predicted standard deviation (>= 0), broadcast against `mean`.
    f_min : float or array_like
        Best objective value observed so far (the threshold), broadcast against `mean`;
        ``-inf`` gives ``-inf``.

    Returns
    -------
    ndarray
        ``log EI``; finite wherever ``std > 0`` and ``f_min > -inf``, and
        ``log(max(f_min - mean, 0))`` where ``std == 0`` (``-inf`` for no improvement).

    Examples
    --------
    >>> float(np.exp(log_expected_improvement(0.0, 1.0, 0.0)))  # = phi(0)
    0.3989422804014327
    """
    mean, std = _check(mean, std)
    mean, std, f_min = np.broadcast_arrays(mean, std, np.asarray(f_min, dtype=float))
    out = np.empty(mean.shape)
    pos = std > 0
    with np.errstate(invalid="ignore"):
        z = (f_min[pos] - mean[pos]) / std[pos]
    out[pos] = np.log(std[pos]) + _log_h(np.where(np.isneginf(f_min[pos]), -np.inf, z))
    with np.errstate(divide="ignore"):
        out[~pos] = np.log(np.maximum(f_min[~pos] - mean[~pos], 0.0))
    return out


def log_expected_improvement_gradient(mean, std, f_min):
    """Return the derivatives of :func:`log_expected_improvement` by `mean` and by `std`.

    With ``z = (f_min - mean) / std`` and ``h(z) = z Phi(z) + phi(z)``,
    ``d log EI / d mean = -Phi(z) / (std h(z))`` and ``d log EI / d std = phi(z) / (std
    h(z))``, the ratios taken as differences of logarithms (no overflow for any ``z``).

    Parameters
    ----------
    mean : array_like
        Predicted mean.
    std : array_like
        Predicted standard deviation (>= 0), broadcast against `mean`.
    f_min : float or array_like
        The threshold.

    Returns
    -------
    dmean, dstd : ndarray
        The derivatives; 0 where ``std == 0`` or ``f_min`` is ``-inf``.

    Examples
    --------
    >>> dm, ds = log_expected_improvement_gradient(0.0, 1.0, 0.0)  # z = 0: h = phi(0)
    >>> round(float(dm), 6), round(float(ds), 6)  # -Phi(0) / phi(0), 1
    (-1.253314, 1.0)
    """
    mean, std = _check(mean, std)
    mean, std, f_min = np.broadcast_arrays(mean, std, np.asarray(f_min, dtype=float))
    dmean, dstd = np.zeros(mean.shape), np.zeros(mean.shape)
    pos = (std > 0) & np.isfinite(f_min)
    s = std[pos]
    z = (f_min[pos] - mean[pos]) / s
    log_h = _log_h(z)
    dmean[pos] = -np.exp(log_ndtr(z) - log_h) / s
    dstd[pos] = np.exp(-0.5 * z**2 - _LOG_2PI_HALF - log_h) / s
    return dmean, dstd


def expected_improvement(mean, std, f_min):
    """Return the expected improvement ``E[max(f_min - Y, 0)]`` for ``Y ~ N(mean, std^2)``.

    Parameters
    ----------
    mean : array_like
        Predicted mean.
    std : array_like
        Predicted standard deviation (>= 0), broadcast against `mean`.
    f_min : float
        Best objective value observed so far.

    Returns
    -------
    ndarray
        Expected improvement, >= 0.

    Examples
    --------
    >>> expected_improvement([0.0, 1.0], [1.0, 0.0], 0.5).round(6).tolist()  # 0 for no spread
    [0.697797, 0.0]
    """
    return np.exp(log_expected_improvement(mean, std, f_min))


def log_probability_of_feasibility(mean, std, lower=-np.inf, upper=0.0):
    """Return ``log P(lower <= G <= upper)`` for ``G ~ N(mean, std^2)``.

    Parameters
    ----------
    mean : array_like
        Predicted mean of the constraint.
    std : array_like
        Predicted standard deviation (>= 0).
    lower, upper : array_like
        Feasible interval, broadcast against `mean`; the default ``G <= 0``.

    Returns
    -------
    ndarray
        Log-probability; 0 or ``-inf`` where ``std == 0``.

    Examples
    --------
    >>> np.round(log_probability_of_feasibility([0.0, -1.0], [1.0, 0.0]), 6).tolist()  # log 1/2
    [-0.693147, 0.0]
    """
    mean, std = _check(mean, std)
    lower, upper = np.broadcast_to(lower, mean.shape), np.broadcast_to(upper, mean.shape)
    out = np.empty(mean.shape)
    pos = std > 0
    s = std[pos]
    lb = log_ndtr((upper[pos] - mean[pos]) / s)
    with np.errstate(invalid="ignore"):
        la = log_ndtr((lower[pos] - mean[pos]) / s)
        diff = np.where(np.isneginf(la), -np.inf, la - lb)
    # log(Phi(b) - Phi(a)) = log Phi(b) + log(1 - exp(log Phi(a) - log Phi(b)))
    with np.errstate(divide="ignore"):
        tail = np.where(diff < 0, log1mexp(np.minimum(diff, -1e-300)), -np.inf)
    out[pos] = lb + tail
    inside = (mean[~pos] >= lower[~pos]) & (mean[~pos] <= upper[~pos])
    out[~pos] = np.where(inside, 0.0, -np.inf)
    return out


def log_probability_of_feasibility_gradient(mean, std, lower=-np.inf, upper=0.0):
    """Return the derivatives of :func:`log_probability_of_feasibility` by `mean` and `std`.

    With ``a = (lower - mean) / std``, ``b = (upper - mean) / std`` and ``P = Phi(b) -
    Phi(a)``, ``d log P / d mean = (phi(a) - phi(b)) / (std P)`` and ``d log P / d std =
    (a phi(a) - b phi(b)) / (std P)``, each ratio ``phi / P`` taken as a difference of
    logarithms (no overflow far outside the interval); an infinite bound contributes 0.

    Parameters
    ----------
    mean : array_like
        Predicted mean of the constraint.
    std : array_like
        Predicted standard deviation (>= 0).
    lower, upper : array_like
        Feasible interval, broadcast against `mean`; the default ``G <= 0``.

    Returns
    -------
    dmean, dstd : ndarray
        The derivatives; 0 where ``std == 0`` or the log-probability is ``-inf``.

    Examples
    --------
    >>> dm, ds = log_probability_of_feasibility_gradient(0.0, 1.0)  # P = 1/2 at b = 0
    >>> round(float(dm), 6), round(float(ds), 6)  # -phi(0) / (1/2), 0
    (-0.797885, 0.0)
    """
    mean, std = _check(mean, std)
    lower, upper = np.broadcast_to(lower, mean.shape), np.broadcast_to(upper, mean.shape)
    log_p = log_probability_of_feasibility(mean, std, lower, upper)
    dmean, dstd = np.zeros(mean.shape), np.zeros(mean.shape)
    pos = (std > 0) & np.isfinite(log_p)
    s, lp = std[pos], log_p[pos]
    parts = []
    for bound in (lower[pos], upper[pos]):
        finite = np.isfinite(bound)
        z = np.where(finite, (bound - mean[pos]) / s, 0.0)
        ratio = np.where(finite, np.exp(-0.5 * z**2 - _LOG_2PI_HALF - lp), 0.0)  # phi / P
        parts.append((ratio, z * ratio))
    (ra, za), (rb, zb) = parts
    dmean[pos] = (ra - rb) / s
    dstd[pos] = (za - zb) / s
    return dmean, dstd


def probability_of_feasibility(mean, std, lower=-np.inf, upper=0.0):
    """Return ``P(lower <= G <= upper)``; see :func:`log_probability_of_feasibility`.

    Parameters
    ----------
    mean : array_like
        Predicted mean of the constraint.
    std : array_like
        Predicted standard deviation (>= 0).
    lower, upper : array_like
        Feasible interval; the default ``G <= 0``.

    Returns
    -------
    ndarray
        Probability in ``[0, 1]``.

    Examples
    --------
    >>> probability_of_feasibility([0.0, 1.0], 1.0, lower=-1.0, upper=[1.0, 1.0]).round(4).tolist()
    [0.6827, 0.4772]
    """
    return np.exp(log_probability_of_feasibility(mean, std, lower, upper))
