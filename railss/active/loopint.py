r"""The closed loop by the direct frequency integral, on any track: accelerations and actuators.

The reference route of the closed loop, and the only one for a spectrum
without a stable factor (the FRA spectra, a measured Welch estimate;
:func:`railss.track.excitation.closed_loop_track`).  At each frequency the loop
is solved from the second-order model, the sensor rows and ``K(iω)``
(:func:`railss.active.closedloop.loop_response`: no closed-loop state space),

.. math::  (K + iωC − ω^2 M − B_f S K(iω) Y(iω))\, q = (R + iωP)\, η,

and the signals follow from ``q``: the carbody accelerations ``−ω² q``
(then Wa·Wb), the forces ``K(iω) Y(iω) q``, the secondary deflections
``d_sec_i`` and each actuator's relative velocity (``iω d_sec_i`` for
``F_sec_i``, ``v_<pos>`` for ``F_x<pos>``), the signals of
:attr:`railss.active.closedloop.ClosedLoop.aux_names`.  The integral of eq. (29)
over the track's band with the exact delays ``exp(iωτ_j)`` is that of
:func:`railss.covariance.integral.covariance_integral`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..covariance.integral import covariance_integral
from ..standards.weighting import wab_response
from ..vehicle.params import Vehicle
from .closedloop import ClosedLoop, _LoopResponse, _response_rows
from .plant import SECONDARY_ACTUATORS

__all__ = ["loop_aux_response", "loop_integral", "loop_integrals"]


@dataclass(frozen=True, eq=False)
class _IntegralView:
    """What :func:`railss.covariance.integral.covariance_integral` reads, for the closed loop."""

    vehicle: Vehicle
    standard: str
    n_carbody: int
    vehicle_poles: tuple
    eom: _LoopResponse
    subject: str = "closed-loop"


def _view(cl: ClosedLoop) -> _IntegralView:
    return _IntegralView(cl.vehicle, cl.standard, cl.n_carbody, (cl.poles,), _LoopResponse(cl))


def loop_integral(
    cl: ClosedLoop, V: float, track, *, rtol: float = 1e-10
) -> tuple[np.ndarray, float]:
    """Covariance of the weighted carbody accelerations by the direct frequency integral.

    The error-controlled integral of :func:`railss.covariance.integral.covariance_integral`
    over the closed-loop response, solved at each frequency from the
    second-order model, the sensor rows and ``K(iω)`` (no state-space
    closed loop), with the exact delay factors ``exp(iωτ_j)``: the reference.

    Parameters
    ----------
    cl : ClosedLoop
    V : float
        Speed, m/s.
    track : float, str or TrackSpectrum
        The A of eq. (23), rad·m, or any track of
        :func:`railss.track.spectra.track_spectrum` (FRA, a measured estimate, ...).
    rtol : float
        Relative tolerance of the integral.

    Returns
    -------
    cov : ndarray, shape (nc, nc)
    error : float
        The estimated relative error.
    """
    return covariance_integral(_view(cl), V, track, rtol=rtol)


def _aux_rows(cl: ClosedLoop) -> tuple[np.ndarray, ...]:
    """Sensor rows of ``d_sec1``, ``d_sec2`` and ``v_<pos>`` of each carbody actuator (cached)."""
    cached = cl.__dict__.get("_aux_rows")
    if cached is None:
        nb, act_x, at, xs, *_ = cl.wiring
        names = ["d_sec1", "d_sec2"] + [
            "v_" + u[2:] for u in cl.actuators if u not in SECONDARY_ACTUATORS
        ]
        cached = _response_rows(cl.vehicle, cl.model, nb, act_x, at, xs, names)[1:]
        cl.__dict__["_aux_rows"] = cached
    return cached


def loop_aux_response(cl: ClosedLoop, omega) -> tuple[np.ndarray, np.ndarray]:
    """Carbody accelerations and the actuator signals per unit axle input, solved directly.

    Parameters
    ----------
    cl : ClosedLoop
    omega : array_like
        Angular frequencies, rad/s.

    Returns
    -------
    acc : ndarray, complex, shape (len(omega), nc, 4)
        Carbody-coordinate accelerations (unweighted).
    aux : ndarray, complex, shape (len(omega), len(cl.aux_names), 4)
        The signals of ``cl.aux_names``: each force, ``d_sec1``, ``d_sec2``,
        each actuator's relative velocity.
    """
    _, Sq, Sv, Sa, _, _ = cl.response
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    iw, w2 = 1j * w[:, None, None], (w**2)[:, None, None]
    q = _LoopResponse(cl).solve(w)
    force = cl.k_frequency(w) @ (Sq + iw * Sv - w2 * Sa) @ q
    Rq, Rv, Ra = _aux_rows(cl)
    z = (Rq + iw * Rv - w2 * Ra) @ q  # d_sec1, d_sec2, v at each carbody actuator
    rel, k = [], 2
    for name in cl.actuators:
        if name in SECONDARY_ACTUATORS:  # d_sec_i' = iω d_sec_i
            rel.append(iw[:, 0] * z[:, SECONDARY_ACTUATORS.index(name)])
        else:
            rel.append(z[:, k])
            k += 1
    aux = np.concatenate([force, z[:, :2], np.stack(rel, axis=1)], axis=1)
    return -w2 * q[:, : cl.n_carbody], aux


def loop_integrals(
    cl: ClosedLoop, V: float, track, *, rtol: float = 1e-10
) -> tuple[np.ndarray, np.ndarray, float]:
    """Both covariances of :func:`railss.active.loopcov.loop_covariances` by the direct integral.

    One error-controlled integral (:func:`railss.covariance.integral.covariance_integral`)
    of the Wa·Wb-weighted accelerations and the unweighted actuator signals
    of :func:`loop_aux_response`, stacked, over the track's band: any
    spectrum, with or without a stable factor.

    Parameters
    ----------
    cl : ClosedLoop
    V : float
        Speed, m/s.
    track : float, str or TrackSpectrum
        Any track of :func:`railss.track.spectra.track_spectrum`.
    rtol : float
        Relative tolerance of the integral (entry by entry).

    Returns
    -------
    acc : ndarray, shape (nc, nc)
        Covariance of the weighted carbody-coordinate accelerations (eq. 29).
    aux : ndarray, shape (len(cl.aux_names),) * 2
        Covariance of the actuator signals, for :func:`railss.active.loopcov.actuator_rows`.
    error : float
        The estimated relative error.
    """

    def response(w):
        acc, aux = loop_aux_response(cl, w)
        return np.concatenate([wab_response(1j * w, cl.standard)[:, None, None] * acc, aux], 1)

    X, err = covariance_integral(_view(cl), V, track, rtol=rtol, response=response)
    m = cl.n_carbody
    return X[:m, :m], X[m:, m:], err
