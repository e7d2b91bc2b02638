r"""Exact covariances of a closed loop, its actuator table, and the direct-integral reference.

The closed loop of :func:`railss.active.closedloop.closed_loop` is LTI in the four
delayed axle inputs, so the exact covariance methods of :mod:`railss.covariance.spectral`
carry over:

* :func:`loop_covariances` (residue form, the default): the per-axle
  transfer ``H_j(s) = C (sI - A_{cl})^{-1} (B_{η,j} + s B_{η',j}) + D_{η,j}
  + s D_{η',j}`` in partial fractions over the closed-loop poles, times the
  shaping filter (and Wa·Wb for the accelerations); ``R_jk(Δ)`` as a sum of
  ``e^{pΔ}`` terms, the shaping filter's two poles among them (one speed;
  :mod:`railss.active.loopbatch` is the same form batched over many speeds, with
  speed-independent tables).  Where a closed-loop pole meets a pole of the
  shaping filter (at one speed), the joint state ``[η, η', ξ_p]`` with ``ξ_p' = p ξ_p
  + η`` gives the same exactly.  Where poles of the speed-independent part
  nearly coincide (a closed-loop pole on a Wa·Wb pole, nearly dependent
  eigenvectors) it falls back to
* the Lyapunov form: shaping filter (its states are ``η`` and ``η'``
  exactly, so a term in ``η'`` needs no shift) → (Wa·Wb →) one copy of the
  closed loop per axle, ``R_jk(Δ) = C_j expm(A Δ) P C_kᵀ``;
* :func:`loop_integral`, :func:`railss.active.loopint.loop_integrals`: the direct
  frequency integral of eq. (29) with the exact delays ``exp(iωτ_j)``, the
  closed-loop response solved at each frequency from
  ``(K + iωC − ω²M − B_f S K(iω) Y(iω)) q = (R + iωP) η`` (``Y`` the sensor
  rows, ``K(iω)`` the controller): the reference, and the route of a
  spectrum without a stable factor (FRA, a measured estimate).

The shaping filter is the track's own (eq. 25 with its A, Ω_c, Ω_r: any
spectrum of the eq. (23) form, :func:`railss.track.excitation.shaping_factor`).

Two covariances per speed: Σ of the weighted accelerations of the carbody
coordinates (the quantity :func:`railss.comfort` maps to N_MV at ``x`` with
``phi(x) Σ phi(x)ᵀ``; the acceleration now includes the force feedthrough
``M⁻¹ B_f u``), and the unweighted actuator signals: each force, the
secondary deflections ``d_sec1``, ``d_sec2`` and each actuator's relative
velocity (``d_sec_i'`` for ``F_sec_i``, the carbody velocity at ``x`` for
``F_x``), so that the mean power ``E[F v]`` is an exact covariance entry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..covariance.batched import rowwise_product
from ..covariance.lyapunov import _pair_lags, acceleration_chain, lagged_lyapunov
from ..covariance.spectral import SpectralModel, _min_gap
from ..errors import InputError
from ..standards.weighting import wab_poles_residues
from ..track.excitation import axle_offsets, closed_loop_track, shaping_factor, shaping_matrices
from .closedloop import ClosedLoop, loop_response
from .loopint import loop_integral, loop_integrals
from .plant import SECONDARY_ACTUATORS

__all__ = [
    "ActuatorRow",
    "actuator_rows",
    "actuator_table",
    "closed_loop_covariance",
    "loop_covariances",
    "loop_integral",
    "loop_residue_terms",
    "loop_response",
    "loop_spectral_model",
]  # loop_integral (railss.active.loopint) and loop_response (railss.active.closedloop) re-exported
_SHAPING_GAP = 1e-5  # residue form within 6e-12 in N_MV at this relative gap (1e-9 at 2e-6)


@dataclass(frozen=True)
class ActuatorRow:
    """r.m.s. force, stroke and mean power of one actuator at one (speed, model).

    Parameters
    ----------
    speed_kmh : float
        Running speed, km/h.
    model : str
        ``flexible`` or ``rigid``.
    name : str
        ``F_sec1``, ``F_sec2`` or ``F_x<pos>``.
    force_rms_N : float
        r.m.s. actuator force, N.
    stroke_rms_m : float or None
        r.m.s. secondary deflection ``d_sec_i`` (carbody at the pivot minus
        bogie bounce), m, for ``F_sec_i``; None for a carbody actuator.
    power_mean_W : float
        Mean mechanical power the actuator delivers, ``E[F v]`` with ``v``
        the relative velocity ``d_sec_i'`` (or the carbody velocity at the
        actuator for ``F_x``), W; negative when it dissipates.
    """

    speed_kmh: float
    model: str
    name: str
    force_rms_N: float
    stroke_rms_m: float | None
    power_mean_W: float

    def to_dict(self) -> dict[str, object]:
        """The row as a JSON-ready dict.

        Returns
        -------
        dict
            ``speed_kmh``, ``model``, ``name``, ``force_rms_N``,
            ``stroke_rms_m``, ``power_mean_W``.
        """
        return {
            "speed_kmh": self.speed_kmh,
            "model": self.model,
            "name": self.name,
            "force_rms_N": self.force_rms_N,
            "stroke_rms_m": self.stroke_rms_m,
            "power_mean_W": self.power_mean_W,
        }


# ------------------------------------------------------------ covariances
@dataclass(frozen=True, eq=False)
class _Modal:
    """Both channels over the fixed poles (closed loop and Wa·Wb), speed-independent.

    Output ``z_j = De[j] η + Dd[j] η' + Σ_p r[j, p] ξ_p`` with ``ξ_p' = p ξ_p + η``:
    the weighted accelerations (``W H_j``: residues at λ and μ, a direct term
    ``(Σ rw) D1`` if W has relative degree 1) and the unweighted actuator
    signals (``H_j``: residues at λ only, ``D0``, ``D1``), stacked.
    """

    poles: np.ndarray
    r: np.ndarray  # (4, n, m)
    De: np.ndarray  # (4, m)
    Dd: np.ndarray  # (4, m)
    m_acc: int
    j: np.ndarray
    k: np.ndarray
    weight: np.ndarray
    offsets: np.ndarray


def _modal(cl: ClosedLoop) -> _Modal:
    cached = cl.__dict__.get("_modal_cache")
    if cached is not None:
        return cached
    poles, r_w, (_, _, D1_w) = cl._weighted
    lam, rho_u, (_, D0_u, D1_u) = cl._unweighted
    nl, nc = len(lam), cl.n_carbody
    r_u = np.zeros((4, len(poles), rho_u.shape[2]), dtype=complex)
    r_u[:, :nl] = rho_u
    rw_sum = wab_poles_residues(cl.standard)[1].sum()
    De = np.concatenate([(rw_sum * D1_w).real, D0_u], axis=1)
    Dd = np.concatenate([np.zeros_like(D1_w), D1_u], axis=1)
    j, k = np.triu_indices(4)
    out = _Modal(
        poles, np.concatenate([r_w, r_u], axis=2), De, Dd, nc, j, k,
        np.where(j == k, 0.5, 1.0), axle_offsets(cl.vehicle),
    )  # fmt: skip
    cl.__dict__["_modal_cache"] = out
    return out


_EXPRL = 1.0 / np.array([math.factorial(k + 1) for k in range(10, -1, -1)])
"""1/(k + 1)! for k = 10, ..., 0: the series of (e^z - 1)/z to z^10 (within 2e-20 for |z| < 0.1)."""


def _phi(p: np.ndarray, s, dt) -> np.ndarray:
    """∫_0^Δ e^{p(Δ-u)} e^{s u} du = (e^{pΔ} - e^{sΔ})/(p - s), also where p ≈ s.

    ``p`` of shape (n,), ``s`` and ``Δ = dt`` numbers or arrays of one shape
    (...): the result has shape (..., n).
    """
    s, dt = np.asarray(s)[..., None], np.asarray(dt)[..., None]
    z = (p - s) * dt
    near = np.abs(z) < 0.1
    with np.errstate(divide="ignore", invalid="ignore"):
        far = (np.exp(p * dt) - np.exp(s * dt)) / (p - s)
    zn = np.where(near, z, 0.0)
    series = np.full(zn.shape, _EXPRL[0], dtype=complex)  # (e^z - 1)/z = Σ z^k / (k + 1)!
    for c in _EXPRL[1:]:
        series *= zn
        series += c
    return np.where(near, np.exp(s * dt) * dt * series, far)


def _joint_state(md: _Modal, V: float, track) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The stationary covariance P of X = [η, η', ξ_1..ξ_n], and the shaping filter's modes.

    P in closed form: the shaping filter's, then ``E[ξ_p f]`` from a 2×2 system
    per pole, ``E[ξ_a ξ_b*]`` from ``p_a + p_b*``.  ``Wf`` diagonalises the
    filter, ``A_f = Wf diag(-a, -b) Wf⁻¹``; ``s0`` are its poles ``-a, -b``.
    """
    p = md.poles
    c2, Oc, Or = shaping_factor(track)  # the spectrum's own shaping poles (eq. 25)
    a, b = V * Oc, V * Or
    g2 = c2 * V**3
    c, kk = a + b, a * b
    P00, P11 = g2 / (2 * c * kk), g2 / (2 * c)  # var η, var η' (x'' + c x' + k x = g w)
    det = (p - a) * (p - b)
    Pxf = np.stack([-P00 * (p - c) / det, -P00 * kk / det], axis=1)  # E[ξ_p (η, η')]
    Pxx = -(Pxf[:, 0][:, None] + np.conj(Pxf[:, 0])[None, :]) / (p[:, None] + np.conj(p)[None, :])
    N = len(p) + 2
    P = np.zeros((N, N), dtype=complex)
    P[0, 0], P[1, 1] = P00, P11
    P[2:, :2] = Pxf
    P[:2, 2:] = Pxf.conj().T
    P[2:, 2:] = Pxx
    return P, np.array([[1.0, 1.0], [-a, -b]]), np.array([-a, -b])


def _modal_covariance(cl: ClosedLoop, V: float, track) -> np.ndarray:
    """Both channels' covariance from the joint state X = [η, η', ξ_1..ξ_n] (exact).

    With P of :func:`_joint_state`, ``E[X(t+Δ) X(t)ᴴ] = e^{AΔ} P`` with the
    coupling block of ``e^{AΔ}`` from :func:`_phi`, exact where a closed-loop
    pole meets a pole of the shaping filter; every axle pair at once.
    """
    md = _modal(cl)
    p = md.poles
    P, Wf, s0 = _joint_state(md, V, track)
    Wi = np.linalg.inv(Wf)
    tau = md.offsets / V
    lag = tau[md.j] - tau[md.k]  # per axle pair (j, k)
    Cf = np.stack([md.De, md.Dd], axis=2)  # (4, m, 2)
    Ef = (Wf * np.exp(np.multiply.outer(lag, s0))[:, None, :]) @ Wi  # (pairs, 2, 2)
    Q = np.swapaxes(_phi(p, s0, lag[:, None]), 1, 2) @ Wi  # (pairs, n, 2)
    rj = np.swapaxes(md.r[md.j], 1, 2)  # (pairs, m, n)
    T = np.concatenate(
        [Cf[md.j] @ Ef + rj @ Q, rj * np.exp(np.multiply.outer(lag, p))[:, None]], axis=2
    )
    Ck = np.concatenate([Cf[md.k], np.swapaxes(md.r[md.k], 1, 2)], axis=2)  # (pairs, m, N)
    X = np.tensordot(md.weight, (T @ P) @ np.swapaxes(Ck, 1, 2).conj(), axes=1).real
    return X + X.T


def _g_fix(md: _Modal, s: np.ndarray) -> np.ndarray:
    """``De + s Dd + Σ_q r[k, q] / (s - q)`` at points s: shape (len(s), 4, m)."""
    s = np.asarray(s)
    n, m = md.r.shape[1], md.r.shape[2]
    inv = 1.0 / (s.ravel()[:, None] - md.poles[None, :])
    out = rowwise_product(inv, np.transpose(md.r, (1, 0, 2)).reshape(n, 4 * m)).reshape(-1, 4, m)
    return out + md.De + s.ravel()[:, None, None] * md.Dd


def loop_residue_terms(cl: ClosedLoop, V: float, track) -> tuple[np.ndarray, ...]:
    """Poles, residues and lag sums of both channels per axle at one speed, shaping included.

    ``z_j = (De_j + s Dd_j + Σ_q r_jq / (s - q)) F(s) w`` with
    ``F(s) = g / ((s + a)(s + b))`` (eq. 25) is strictly proper: its
    partial fractions have the fixed poles q (residues ``r_jq F(q)``) and
    ``-a``, ``-b`` (``G_j(-a) g / (b - a)``, likewise b).  With
    ``U_kp = Σ_q R_kq / (-(p + q))``, ``E[z_j(t + Δ) z_k(t)ᵀ] = Σ_p e^{pΔ}
    R_jp U_kpᵀ`` for ``Δ >= 0`` (the form of :func:`railss.covariance.spectral.residue_terms`).

    Parameters
    ----------
    cl : ClosedLoop
    V : float
        Speed, m/s.
    track : float, str or TrackSpectrum
        A spectrum with a stable factor (:func:`railss.track.excitation.shaping_factor`).

    Returns
    -------
    p : ndarray, shape (n + 2,)
        The closed-loop poles, those of Wa·Wb, then ``-V Ω_c``, ``-V Ω_r``.
    r, U : ndarray, shape (4, n + 2, m)
        The weighted carbody-coordinate accelerations (``cl.n_carbody``
        columns) then the actuator signals of ``cl.aux_names``.
    """
    md = _modal(cl)
    c2, Oc, Or = shaping_factor(track)
    a, b = V * Oc, V * Or
    g = np.sqrt(c2 * V**3)
    s0 = np.array([-a, -b])
    F_at = g / ((md.poles + a) * (md.poles + b))
    res_F = np.array([g / (b - a), g / (a - b)])
    G0 = np.transpose(_g_fix(md, s0), (1, 0, 2))  # (4, 2, m)
    r = np.concatenate([md.r * F_at[None, :, None], G0 * res_F[None, :, None]], axis=1)
    p = np.concatenate([md.poles, s0])
    return p, r, np.matmul(-1.0 / (p[:, None] + p[None, :]), r)  # U: (4, n + 2, m)


def _residue_one(cl: ClosedLoop, V: float, track) -> np.ndarray:
    """Both channels' covariance at one speed (:func:`loop_residue_terms`, summed over axle pairs).

    The one-speed route, without the tables of :mod:`railss.active.loopbatch`.
    """
    p, r, U = loop_residue_terms(cl, V, track)
    j, k, lag, weight = _pair_lags(cl.vehicle, V)
    E = np.exp(lag[:, None] * p[None, :]) * weight[:, None]  # (10, n + 2)
    m = r.shape[2]
    X = ((E[:, :, None] * r[j]).reshape(-1, m).T @ U[k].reshape(-1, m)).real
    return X + X.T


def _chain_block(cl: ClosedLoop, V: float, track, weighted: bool) -> np.ndarray:
    """Lyapunov form: shaping filter → (Wa·Wb →) one closed-loop copy per axle."""
    if weighted:  # the weighted accelerations: the chain fed the track's acceleration
        B_e = cl.B[:, :4] + cl.A @ cl.B[:, 4:8]  # the track velocity folded in
        chain = acceleration_chain(track, V, cl.standard, cl.A, B_e, cl.C_acc)
        return lagged_lyapunov(cl.vehicle, V, *chain, rescale=True)
    C, D = cl.C_aux, cl.D_aux
    Af, Bf = shaping_matrices(track, V)  # states (eta, eta'), no feedthrough
    nv, m = cl.A.shape[0], C.shape[0]
    n = 2 + 4 * nv
    Abig = np.zeros((n, n))
    Abig[:2, :2] = Af
    xi, xi_dot = np.zeros(n), np.zeros(n)
    xi[0], xi_dot[1] = 1.0, 1.0
    Cs = []
    for j in range(4):
        sl = slice(2 + j * nv, 2 + (j + 1) * nv)
        Abig[sl, sl] = cl.A
        Abig[sl, :] += np.outer(cl.B[:, j], xi) + np.outer(cl.B[:, 4 + j], xi_dot)
        Cj = np.zeros((m, n))
        Cj[:, sl] = C
        Cj += np.outer(D[:, j], xi) + np.outer(D[:, 4 + j], xi_dot)
        Cs.append(Cj)
    Bbig = np.zeros((n, 1))
    Bbig[:2] = Bf
    return lagged_lyapunov(cl.vehicle, V, Abig, Bbig, Cs)


def loop_covariances(
    cl: ClosedLoop, V: float, track, *, method: str = "residue"
) -> tuple[np.ndarray, np.ndarray]:
    """Exact covariances of the closed loop at one speed.

    Parameters
    ----------
    cl : ClosedLoop
    V : float
        Speed, m/s.
    track : float, str or TrackSpectrum
        The A of eq. (23), rad·m, or a spectrum with a stable factor (eq. 23
        with any A, Ω_c, Ω_r; :func:`railss.track.excitation.shaping_factor`): its
        own shaping poles ``-V Ω_c``, ``-V Ω_r`` enter.  Without a factor
        (FRA, a measured estimate) an InputError named ``"track"``: take
        :func:`railss.active.loopint.loop_integrals`.
    method : {'residue', 'lyapunov'}
        The residue form falls back to the Lyapunov form where poles nearly
        coincide (a closed-loop pole on a pole of Wa·Wb or of the shaping
        filter, or nearly dependent eigenvectors).

    Returns
    -------
    acc : ndarray, shape (nc, nc)
        Covariance of the Wa·Wb-weighted carbody-coordinate accelerations
        (eq. 29: the variance at ``x`` is ``phi(x) Σ phi(x)ᵀ``).
    aux : ndarray, shape (len(cl.aux_names),) * 2
        Covariance of the forces, ``d_sec1``, ``d_sec2`` and the relative
        velocities (unweighted).
    """
    if method not in ("residue", "lyapunov"):
        raise InputError("method", method, "must be residue or lyapunov")
    _, Oc, Or = shaping_factor(track)
    if method == "residue" and cl.residue_form_ok:
        s0 = np.array([-V * Oc, -V * Or])
        # the residue form keeps 1e-14 but needs the shaping filter's poles apart from
        # the others; the joint-state form is exact there too (1e-10 at the lowest speeds)
        if _min_gap(s0, _modal(cl).poles) > _SHAPING_GAP:
            X = _residue_one(cl, V, track)
        else:
            X = _modal_covariance(cl, V, track)
        m = cl.n_carbody
        return X[:m, :m], X[m:, m:]
    return _chain_block(cl, V, track, True), _chain_block(cl, V, track, False)


def actuator_rows(cl: ClosedLoop, speed_kmh, aux: np.ndarray) -> list[ActuatorRow]:
    """The actuator table from the second covariance of :func:`loop_covariances`.

    Parameters
    ----------
    cl : ClosedLoop
    speed_kmh : float or sequence of float
        One speed, or one per covariance when ``aux`` is a stack.
    aux : ndarray, shape (m, m) or (len(speed_kmh), m, m)

    Returns
    -------
    list of ActuatorRow
        One per (speed, actuator the controller drives), in K's output order.
    """
    aux, f = np.asarray(aux), len(cl.actuators)
    speeds = [float(speed_kmh)] if aux.ndim == 2 else [float(v) for v in speed_kmh]
    aux = aux.reshape(len(speeds), *aux.shape[-2:])
    rms = np.sqrt(np.clip(np.diagonal(aux, axis1=1, axis2=2), 0.0, None)).tolist()
    power = aux[:, np.arange(f), f + 2 + np.arange(f)].tolist()
    k = {name: f + i for i, name in enumerate(SECONDARY_ACTUATORS)}
    return [
        ActuatorRow(v, cl.model, n, r[i], r[k[n]] if n in k else None, w[i])
        for v, r, w in zip(speeds, rms, power, strict=True)
        for i, n in enumerate(cl.actuators)
    ]


def actuator_table(rows) -> str:
    """The actuator rows as text, one line each, under a header.

    Parameters
    ----------
    rows : iterable of ActuatorRow

    Returns
    -------
    str
    """
    lines = [
        f"{'speed [km/h]':>12}  {'model':<8}  {'actuator':<10}  {'force rms [N]':>13}  "
        f"{'stroke rms [mm]':>15}  {'mean power [W]':>14}"
    ]
    for r in rows:
        stroke = "-" if r.stroke_rms_m is None else f"{r.stroke_rms_m * 1e3:.4f}"
        lines.append(
            f"{r.speed_kmh:12.6g}  {r.model:<8}  {r.name:<10}  {r.force_rms_N:13.2f}  "
            f"{stroke:>15}  {r.power_mean_W:14.3f}"
        )
    return "\n".join(lines)


def closed_loop_covariance(
    cl: ClosedLoop, V: float, track, method: str = "covariance"
) -> tuple[np.ndarray, np.ndarray]:
    """The two covariances of :func:`loop_covariances` for a method of :func:`railss.comfort`.

    Parameters
    ----------
    cl : ClosedLoop
    V : float
        Speed, m/s.
    track : float, str or TrackSpectrum
        Any track of :func:`railss.track.spectra.track_spectrum`.
    method : {'covariance', 'lyapunov', 'integral'}
        ``covariance`` and ``lyapunov`` are the exact forms of
        :func:`loop_covariances`; ``integral`` takes both covariances from
        :func:`railss.active.loopint.loop_integrals`, as does a spectrum without a
        stable factor whatever the method (:func:`railss.track.excitation.closed_loop_track`).

    Returns
    -------
    acc, aux : ndarray
    """
    spec, method = closed_loop_track(track, method)
    if method == "integral":
        return loop_integrals(cl, V, spec)[:2]
    return loop_covariances(cl, V, spec, method="lyapunov" if method == "lyapunov" else "residue")


def loop_spectral_model(cl: ClosedLoop) -> SpectralModel:
    """The closed loop as a :class:`railss.covariance.spectral.SpectralModel` (for the time-domain
    run).

    Its ``state_space`` is ``(A, B_η + A B_η', C_acc, D_η + C_acc B_η')``, so that
    :mod:`railss.timedomain.cascade` and :mod:`railss.timedomain.scatter` carry over unchanged.

    Parameters
    ----------
    cl : ClosedLoop

    Returns
    -------
    SpectralModel

    Raises
    ------
    InputError
        When the carbody accelerations depend on ``η'`` directly (feedthrough
        from ``acc_bogie1/2``): the run's axle inputs are displacements only.
    """
    from ..model.eom import physical_model

    C, D, Bd = cl.C_acc, cl.D_acc, cl.B[:, 4:]
    if np.any(np.abs(D[:, 4:]) > 1e-12 * max(np.abs(D).max(), 1e-300)):
        rule = "must not feed acc_bogie1/2 straight through to a force for a time-domain run"
        raise InputError("controller", "feedthrough from the track rates", rule)
    sm = SpectralModel(cl.vehicle, cl.model, cl.standard, physical_model(cl.vehicle, cl.model))
    sm.__dict__["state_space"] = (cl.A, cl.B[:, :4] + cl.A @ Bd, C, D[:, :4] + C @ Bd)
    return sm
