"""The cascade axle inputs → vehicle → Wa·Wb in modal form, exact for a first-order hold.

Every pole λ of the vehicle and of Wa·Wb is a scalar recursion run by
:func:`scipy.signal.lfilter`; the residues follow from the realizations of
:attr:`railss.covariance.spectral.SpectralModel.state_space` and
:func:`railss.standards.weighting.wab_abcd` (see ``docs/simulation.rst``, "Axles,
vehicle and weighting").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..covariance.spectral import SpectralModel
from ..errors import InputError
from ..standards.weighting import wab_abcd

__all__ = [
    "TRANSIENT_TIME_CONSTANTS",
    "ModalCascade",
    "accelerations",
    "modal_cascade",
    "modal_response",
    "transient_time",
    "weighted_response",
]

TRANSIENT_TIME_CONSTANTS = 10.0
"""Start-up transient discarded, in units of the slowest time constant of the cascade."""


@dataclass(frozen=True, eq=False)
class ModalCascade:
    """Poles and residues of ``eta_j → vehicle → point acceleration → Wa·Wb``.

    The weighted acceleration at point p is
    ``Σ_v c[p, v] F_v[b_v · u] + Σ_w (r[p, w] F_w[d_w · u])`` with ``F_λ``
    the first-order filter ``1/(s − λ)`` and ``u`` the axle inputs.

    Parameters
    ----------
    vehicle_poles : ndarray, shape (nv,)
        Poles λ_v of the vehicle realization.
    vehicle_in : ndarray, shape (nv, 4)
        Rows b_v mixing the axle inputs into each vehicle mode.
    vehicle_out : ndarray, shape (P, nv)
        ``W(λ_v) · (phi C V)[p, v]``.
    weight_poles : ndarray, shape (nw,)
        Poles μ_w of Wa·Wb.
    weight_in : ndarray, shape (P, nw, 4)
        ``H_pj(μ_w)``, the point acceleration per axle input at each weighting pole.
    weight_out : ndarray, shape (nw,)
        Residues of Wa·Wb.
    vehicle_acc : ndarray, shape (P, nv)
        ``(phi C V)[p, v]``: the unweighted point acceleration per vehicle mode.
    direct : ndarray, shape (P, 4)
        ``phi D``: the direct term of the unweighted point acceleration.
    """

    vehicle_poles: np.ndarray
    vehicle_in: np.ndarray
    vehicle_out: np.ndarray
    weight_poles: np.ndarray
    weight_in: np.ndarray
    weight_out: np.ndarray
    vehicle_acc: np.ndarray
    direct: np.ndarray

    @property
    def poles(self) -> np.ndarray:
        """All poles of the cascade (the weighting's once).

        Returns
        -------
        ndarray
            The vehicle poles followed by the poles of Wa·Wb.
        """
        return np.concatenate([self.vehicle_poles, self.weight_poles])


def modal_cascade(sm: SpectralModel, phi: np.ndarray) -> ModalCascade:
    """Modal form of the vehicle realization followed by Wa·Wb at points `phi`.

    Parameters
    ----------
    sm : SpectralModel
        Provides ``state_space = (A, B_eff, C_acc, D_acc)`` and the weighting
        standard.
    phi : ndarray, shape (P, nc)
        Rows of :func:`railss.model.eom.carbody_shape` for the requested points.

    Returns
    -------
    ModalCascade
        Poles and residues of the cascade.
    """
    A, B, C, D = sm.state_space
    lam, Vv = np.linalg.eig(A)
    b = np.linalg.solve(Vv, B)  # (nv, 4)
    c = phi @ C @ Vv  # (P, nv)
    Aw, Bw, Cw, Dw = wab_abcd(sm.standard)
    mu, Vw = np.linalg.eig(Aw)
    rw = (Cw @ Vw)[0] * np.linalg.solve(Vw, Bw)[:, 0]  # residues of Wa·Wb
    if np.any(Dw):  # pragma: no cover - Wa·Wb is strictly proper
        raise RuntimeError("Wa·Wb must be strictly proper")
    b, c = _drop_coincident(lam, mu, b, c)
    near = b.any(axis=1)  # the modes left
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(near[None, :], 1.0 / (mu[:, None] - lam[None, :]), 0.0)
    W_at_lam = -(rw @ inv)
    # H_p(mu_w) per axle: c (mu - lam)^-1 b + phi D
    H_at_mu = np.einsum("pv,wv,vj->pwj", c, inv, b)
    H_at_mu = H_at_mu + (phi @ D)[:, None, :]
    return ModalCascade(
        vehicle_poles=lam,
        vehicle_in=b,
        vehicle_out=c * W_at_lam[None, :],
        weight_poles=mu,
        weight_in=H_at_mu,
        weight_out=rw,
        vehicle_acc=c,
        direct=phi @ D,
    )


COINCIDENCE = 1e-8
"""Poles λ (vehicle) and μ (Wa·Wb) coincide when ``|λ − μ| < COINCIDENCE · max(|λ|, |μ|)``."""

_SILENT = 1e-12  # a mode's share of the largest residue ||c_v|| ||b_v|| below which it is silent


def _drop_coincident(lam, mu, b, c):
    """``b``, ``c`` with the silent modes that coincide with a pole of Wa·Wb zeroed.

    A mode the axles do not excite (or the points do not see), such as an
    actuator that a zero gain leaves alone, adds nothing, whatever its pole;
    an audible mode on a pole of Wa·Wb has no partial fractions, an InputError.
    """
    gap = np.abs(lam[:, None] - mu[None, :])
    scale = np.maximum(np.abs(lam)[:, None], np.abs(mu)[None, :])
    hit = np.flatnonzero(np.any(gap < COINCIDENCE * scale, axis=1))
    if not len(hit):
        return b, c
    share = np.linalg.norm(c, axis=0) * np.linalg.norm(b, axis=1)
    loud = hit[share[hit] > _SILENT * max(share.max(), 1e-300)]
    if len(loud):
        pole = lam[loud[0]]
        raise InputError(
            "vehicle", f"pole {pole.real:.6g}{pole.imag:+.6g}j",
            f"coincides with a pole of the Wa·Wb weighting (to {COINCIDENCE:g} of its size), "
            "which the modal time-domain cascade cannot resolve: change a parameter, the "
            "controller or the actuator slightly",
        )  # fmt: skip
    b, c = b.copy(), c.copy()
    b[hit], c[:, hit] = 0.0, 0.0
    return b, c


def _foh_filter(lam: complex, f: np.ndarray, h: float) -> np.ndarray:
    """Exact first-order-hold response of ``m' = lam m + f`` from the static state of f[0]."""
    import scipy.signal  # here, not at import time: it costs ~0.4 s of CLI start-up

    z = lam * h
    E = np.exp(z)
    em1 = np.expm1(z)
    # (e^z - 1 - z) / z² by its series where the difference would cancel
    g1 = h * (0.5 + z / 6 + z**2 / 24) if abs(z) < 1e-4 else (em1 - z) / (lam * z)
    g0 = em1 / lam - g1
    m_ss = -f[0] / lam
    zi = np.array([g0 * f[0] + E * m_ss])
    out, _ = scipy.signal.lfilter(np.array([g1, g0]), np.array([1.0, -E]), f, zi=zi)
    return out


def weighted_response(cascade: ModalCascade, u: np.ndarray, dt: float) -> np.ndarray:
    """Weighted accelerations for axle inputs u, exact for a first-order hold.

    Parameters
    ----------
    cascade : ModalCascade
        The cascade, from :func:`modal_cascade`.
    u : ndarray, shape (N, 4)
        Irregularity under axles 1-4 at the sampling instants, m.
    dt : float
        Sampling interval, s.

    Returns
    -------
    ndarray, shape (N, P)
        Wa·Wb-weighted vertical acceleration at each point, m/s², starting
        from the static equilibrium of ``u[0]``.
    """
    return _response(cascade, u, dt, raw=False)[1]


def accelerations(cascade: ModalCascade, u: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Unweighted and weighted accelerations for axle inputs u, exact for a first-order hold.

    The unweighted acceleration reuses the vehicle's modal recursions, so it
    costs a few additions per step; the weighted one is that of
    :func:`weighted_response`, to the last bit.

    Parameters
    ----------
    cascade : ModalCascade
        The cascade, from :func:`modal_cascade`.
    u : ndarray, shape (N, 4)
        Irregularity under axles 1-4 at the sampling instants, m.
    dt : float
        Sampling interval, s.

    Returns
    -------
    a : ndarray, shape (N, P)
        Vertical acceleration at each point, m/s².
    a_w : ndarray, shape (N, P)
        The same after Wa·Wb, m/s²; both start from the static equilibrium
        of ``u[0]``.
    """
    return _response(cascade, u, dt, raw=True)


_BLOCK_BYTES = 64 * 2**20  # the modal records of one block of modes


def modal_response(
    poles: np.ndarray, inputs: np.ndarray, outputs, u: np.ndarray, dt: float
) -> list[np.ndarray]:
    """Outputs of a system in modal form for inputs u, exact for a first-order hold.

    Each pole λ_v is the scalar recursion of ``m_v' = λ_v m_v + b_v · u``
    (one per complex-conjugate pair, from the static state of ``u[0]``); each
    output matrix ``c`` gives ``y[:, p] = Σ_v c[p, v] m_v`` (real), summed by
    blocks of modes whose records take at most 64 MiB (one matrix product per
    block, so the cost grows as modes × steps).  The
    vehicle part of :func:`accelerations` and the actuator signals of
    :mod:`railss.timedomain.actuator_records` are this recursion.

    Parameters
    ----------
    poles : ndarray, shape (nv,)
        Poles λ_v, in complex-conjugate pairs.
    inputs : ndarray, shape (nv, n_in)
        Rows b_v mixing the inputs into each mode.
    outputs : sequence of ndarray, each of shape (P_i, nv)
        Output matrices c over the modes; all share the recursions.
    u : ndarray, shape (N, n_in)
        Inputs at the sampling instants.
    dt : float
        Sampling interval, s.

    Returns
    -------
    list of ndarray, shape (N, P_i)
        One record per output matrix, no direct term.
    """
    u = np.asarray(u, dtype=float)
    ys = [np.zeros((u.shape[0], c.shape[0])) for c in outputs]
    upper = np.flatnonzero(np.asarray(poles).imag >= 0)
    scale = np.where(np.asarray(poles).imag > 0, 2.0, 1.0)  # a conjugate pair counts twice
    block = max(1, _BLOCK_BYTES // (16 * max(u.shape[0], 1)))  # modes per block
    for i in range(0, len(upper), block):
        vs = upper[i : i + block]
        M = np.empty((u.shape[0], len(vs)), dtype=complex)
        for k, v in enumerate(vs):
            M[:, k] = _foh_filter(poles[v], u @ inputs[v], dt)
        for y, c in zip(ys, outputs, strict=True):
            y += (M @ (scale[vs] * c[:, vs]).T).real
    return ys


def _response(cascade: ModalCascade, u: np.ndarray, dt: float, *, raw: bool):
    u = np.asarray(u, dtype=float)
    P = cascade.vehicle_out.shape[0]
    outs = (cascade.vehicle_out, cascade.vehicle_acc) if raw else (cascade.vehicle_out,)
    y, *rest = modal_response(cascade.vehicle_poles, cascade.vehicle_in, outs, u, dt)
    for w, mu in enumerate(cascade.weight_poles):
        if mu.imag < 0:
            continue
        for p in range(P):
            m = _foh_filter(mu, u @ cascade.weight_in[p, w], dt)
            y[:, p] += (1.0 if mu.imag == 0 else 2.0) * (cascade.weight_out[w] * m).real
    if not raw:
        return None, y
    a = rest[0]
    a += u @ cascade.direct.T
    return a, y


def transient_time(cascade: ModalCascade) -> float:
    """Start-up time discarded: ``TRANSIENT_TIME_CONSTANTS / min(−Re λ)``, s.

    Parameters
    ----------
    cascade : ModalCascade
        The cascade, from :func:`modal_cascade`.

    Returns
    -------
    float
        Ten time constants of the slowest pole, s.
    """
    sigma = float(np.min(-cascade.poles.real))
    return TRANSIENT_TIME_CONSTANTS / sigma
