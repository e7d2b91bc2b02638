r"""Exact covariance of the weighted carbody accelerations (eq. 29), three ways.

For a speed V the four axles see one irregularity ``eta`` at time offsets
``tau_j = s_j / V`` (eq. 6), where ``s_j`` is the axle's distance ahead of the
carbody centre.  White noise ``w`` of unit intensity through the shaping filter
``F(s) = g / ((s + V Ω_c)(s + V Ω_r))`` has density G(ω) of eq. (25).  The
weighted accelerations of the carbody coordinates are

.. math::  y(t) = \sum_j z_j(t + \tau_j), \qquad z_j = W_{ab}\,H_j\,F\,w,

with ``H_j`` the carbody-coordinate acceleration per unit displacement under
axle j.  Their covariance is the sum over axle pairs of lagged
cross-covariances ``R_jk(tau_j - tau_k)``; the acceleration at a point x is
``phi(x)·y``, so the variance there is the quadratic form ``phi Σ phiᵀ``.

* :func:`covariance_residue` (the fast default) writes every ``z_j`` in
  partial fractions ``Σ_p r_jp/(s - p)``; then
  ``R_jk(Δ) = Σ_p Σ_q r_jp r_kqᵀ e^{p Δ} / (-(p + q))`` for Δ >= 0, exactly.
  Everything that depends on the vehicle alone (its poles and residues, the
  weighting's) is prepared once in a :class:`SpectralModel`.
* :func:`covariance_lyapunov` solves ``A P + P Aᵀ + B Bᵀ = 0`` for the chain
  shaping filter → Wa·Wb → one copy of the vehicle per axle, and forms
  ``R_jk(Δ) = C_j expm(A Δ) P C_kᵀ``.  Slower; the same mathematics in
  state-space form, and the fallback when poles nearly coincide.
* :func:`railss.covariance.integral.covariance_integral` integrates the spectral density of eq. (29)
  with the delay factors ``exp(i ω tau_j)`` and a direct solve of
  ``(K + iωC − ω²M) q = (R + iωP) η`` at each frequency, with an adaptive,
  vectorized Gauss-Kronrod rule: the independent reference.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import InputError
from ..model.eom import EquationsOfMotion
from ..model.memo import Derived
from ..model.prepared import PreparedModel, prepare
from ..model.statespace import first_order
from ..standards.weighting import wab_poles_residues
from ..track.excitation import axle_offsets, shaping_factor
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle
from .lyapunov import _pair_lags, covariance_lyapunov, lagged_lyapunov
from .tables import GAP, _BatchTables, residue_tables

__all__ = [
    "SpectralModel",
    "check_stable",
    "covariance_lyapunov",
    "covariance_residue",
    "lagged_lyapunov",
    "residue_terms",
    "spectral_model",
    "spectral_of",
    "weighted_residues",
]


@dataclass(frozen=True, eq=False)
class SpectralModel(Derived):
    """Everything about one (vehicle, model, weighting) that no speed changes.

    Made once per prepared model and weighting (:func:`spectral_of`) and kept
    on it; later stages keep their tables on it in turn
    (:meth:`~railss.model.memo.Derived.derived`, e.g. the batched tables of
    :func:`railss.covariance.batched.batch_tables`).

    Parameters
    ----------
    vehicle : Vehicle
    model : str
        ``flexible`` or ``rigid``.
    standard : str
        Weighting variant (see :mod:`railss.standards.weighting`).
    eom : EquationsOfMotion
        The vehicle's equations of motion (:func:`railss.model.eom.physical_model`).
    prepared : PreparedModel, optional
        The prepared model it was made from (:func:`spectral_of`).
    """

    vehicle: Vehicle
    model: str
    standard: str
    eom: EquationsOfMotion
    prepared: PreparedModel | None = None

    @property
    def n_carbody(self) -> int:
        """Number of carbody coordinates (z_c, theta_c, T_n...)."""
        return self.eom.n_carbody

    @cached_property
    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B_eff, C_acc, D_acc)``: carbody accelerations per axle displacement.

        With ``eta' = s eta`` folded in, ``H_j(s) = C (sI - A)^{-1} B_j + D_j``
        where ``B = B_eta + A B_eta'`` and ``D = C_acc B_eta' + D_eta``.
        """
        A, B = first_order(self.eom)
        n, nc = self.eom.n_dof, self.n_carbody
        C = A[n : n + nc]
        D_eta, D_dot = B[n : n + nc, :4], B[n : n + nc, 4:]
        if np.any(D_dot):  # pragma: no cover - M is diagonal, P acts on bogies only
            raise RuntimeError("carbody acceleration must not depend on eta_dot directly")
        B_eff = B[:, :4] + A @ B[:, 4:]
        return A, B_eff, C, D_eta + C @ B[:, 4:]

    @cached_property
    def _eigen(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # LAPACK's dgeev directly (numpy.linalg.eig's result, with less overhead):
        # a complex pair's eigenvectors are stored as the real and imaginary parts;
        # scipy.linalg is imported here, as the passive route (railss.model.poles) needs none
        from scipy.linalg.lapack import dgeev

        wr, wi, _, vr, info = dgeev(self.state_space[0], compute_vl=0)
        if info != 0:
            raise np.linalg.LinAlgError(f"eigenvalues did not converge (dgeev info {info})")
        V = vr.astype(complex)
        pair = np.flatnonzero(wi > 0)
        V[:, pair] += 1j * vr[:, pair + 1]
        V[:, pair + 1] = V[:, pair].conj()
        return wr + 1j * wi, V, np.linalg.inv(V)

    @cached_property
    def vehicle_poles(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vehicle poles p_v, residues rho[j, v, c] and feedthrough D0[j, c] of H_j."""
        _, B, C, D = self.state_space
        lam, V, V_inv = self._eigen
        left = V_inv @ B  # (n_states, 4)
        right = C @ V  # (nc, n_states)
        rho = left.T[:, :, None] * right.T[None, :, :]  # rho[j, v, c]
        return lam, rho, D.T.copy()

    @cached_property
    def residue_form_ok(self) -> bool:
        """Whether the partial-fraction (residue) form is well conditioned.

        It is not when a vehicle pole nearly coincides with a weighting pole
        (the residues of the product are then large and cancel) or when the
        vehicle's eigenvectors are nearly dependent (a near-defective pole);
        close vehicle poles with independent eigenvectors, such as the two
        bogie pitch modes, are harmless; :func:`covariance_residue` then
        falls back to the Lyapunov form.
        """
        lam = self.vehicle_poles[0]
        pw = wab_poles_residues(self.standard)[0]
        if _min_gap(lam, pw) <= _GAP:
            return False
        # the Frobenius-norm condition number bounds the 2-norm one from above
        if self._condition < 1e8:
            return True
        return bool(np.linalg.cond(self._eigen[1]) < 1e8)

    @cached_property
    def _condition(self) -> float:
        """``‖V‖_F ‖V⁻¹‖_F`` of the eigenvectors (set by :func:`spectral_model`)."""
        _, V, V_inv = self._eigen
        return float(np.linalg.norm(V) * np.linalg.norm(V_inv))

    def H(self, s: np.ndarray) -> np.ndarray:
        """Carbody-coordinate accelerations per unit displacement under each axle.

        Parameters
        ----------
        s : array_like of complex
            Laplace variable, rad/s.

        Returns
        -------
        ndarray, shape (len(s), 4, nc)
            ``H_j(s)`` from the vehicle's poles and residues.
        """
        lam, rho, D0 = self.vehicle_poles
        s = np.atleast_1d(s)
        return D0 + np.swapaxes(np.matmul(1.0 / (s[:, None] - lam), rho), 0, 1)

    @cached_property
    def weighted_poles(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Poles, residues rG[j, p, c] of G_j = Wa·Wb·H_j, and -1/(p + q)."""
        return weighted_residues(*self.vehicle_poles, self.standard)

    def G(self, s: np.ndarray) -> np.ndarray:
        """Weighted response ``G_j(s) = Wa·Wb(s) H_j(s)`` (eqs. 27-28).

        Parameters
        ----------
        s : array_like of complex
            Laplace variable, rad/s.

        Returns
        -------
        ndarray, shape (len(s), 4, nc)
        """
        poles, r, _ = self.weighted_poles
        s = np.atleast_1d(s)
        return np.swapaxes(np.matmul(1.0 / (s[:, None] - poles), r), 0, 1)

    @cached_property
    def batch_tables(self) -> _BatchTables:
        """The speed-independent tables of :func:`railss.covariance.batched.covariance_batch`."""
        return residue_tables(*self.weighted_poles, axle_offsets(self.vehicle))


def weighted_residues(
    lam: np.ndarray, rho: np.ndarray, D0: np.ndarray, standard: str = "en12299"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Poles and residues of the weighted responses ``G_j = Wa·Wb·H_j`` (eqs. 27-28).

    The poles of ``G_j`` are the vehicle's and the weighting's; at a vehicle
    pole the residue is ``rho · W(p)``, at a weighting pole ``H_j(p) r_W``.
    Any leading axes (a stack of vehicles) are carried through.

    Parameters
    ----------
    lam : ndarray, complex, shape (..., ns)
        Vehicle poles.
    rho : ndarray, complex, shape (..., 4, ns, nc)
        Their residues ``rho[j, v, c]`` (:attr:`SpectralModel.vehicle_poles`).
    D0 : ndarray, shape (..., 4, nc)
        Feedthrough of ``H_j``.
    standard : str
        Weighting variant (see :mod:`railss.standards.weighting`).

    Returns
    -------
    poles : ndarray, shape (..., n)
    r : ndarray, shape (..., 4, n, nc)
        Residues ``rG[j, p, c]``.
    M : ndarray, shape (..., n, n)
        ``-1 / (p + q)``.
    """
    pw, rw = wab_poles_residues(standard)
    inv = 1.0 / (lam[..., :, None] - pw)  # 1 / (p_v - p_w); its negative transpose for H
    W_at_v = inv @ rw  # Wa·Wb at the vehicle poles, from its residues
    H_at_w = np.matmul(-np.swapaxes(inv, -1, -2)[..., None, :, :], rho)
    H_at_w += D0[..., :, None, :]  # (..., 4, 8, nc)
    poles = np.empty((*lam.shape[:-1], lam.shape[-1] + len(pw)), dtype=complex)
    poles[..., : lam.shape[-1]], poles[..., lam.shape[-1] :] = lam, pw
    r = np.concatenate([rho * W_at_v[..., None, :, None], H_at_w * rw[:, None]], axis=-2)
    return poles, r, -1.0 / (poles[..., :, None] + poles[..., None, :])


def spectral_model(
    vehicle: Vehicle, model: str = "flexible", standard: str = "en12299"
) -> SpectralModel:
    """Prepare the speed-independent part of the covariance computation (public entry point).

    Checks the vehicle and takes its prepared model
    (:func:`railss.model.prepared.prepare`); the spectral model is
    :func:`spectral_of` it.

    Parameters
    ----------
    vehicle : Vehicle
    model : {'flexible', 'rigid'}
    standard : {'en12299', 'iso2631'}
        Weighting variant.

    Returns
    -------
    SpectralModel
        Its poles, residues and tables are computed on first use and kept.

    Raises
    ------
    InputError
        As :func:`spectral_of`.
    """
    return spectral_of(prepare(as_vehicle(vehicle), model), standard)


def spectral_of(pm: PreparedModel, standard: str = "en12299") -> SpectralModel:
    """The spectral model of a prepared model and a weighting, kept on the prepared model.

    Parameters
    ----------
    pm : PreparedModel
    standard : str
        Weighting variant (see :mod:`railss.standards.weighting`).

    Returns
    -------
    SpectralModel
        The same object for every call with this ``pm`` and ``standard``.

    Raises
    ------
    InputError
        The vehicle's matrices overflow double precision, or the vehicle is
        not asymptotically stable (an undamped mode has an infinite response
        variance under white-noise excitation); nothing is kept then.
    """
    return pm.derived(("spectral", standard), lambda: _spectral(pm, standard))


def _spectral(pm: PreparedModel, standard: str) -> SpectralModel:
    overflow = ("vehicle", "parameters", "give matrices that overflow double precision")
    try:
        with np.errstate(over="raise", invalid="raise", divide="raise"):
            sm = SpectralModel(pm.vehicle, pm.model, standard, pm.eom, pm)
            poles = pm.poles  # the ± split if exact
            if not (np.isfinite(poles.lam).all() and np.isfinite(poles.rho).all()):
                raise InputError(*overflow)
    except FloatingPointError:
        raise InputError(*overflow) from None
    except np.linalg.LinAlgError as exc:
        raise InputError("vehicle", "parameters", f"give a singular model ({exc})") from None
    lam = poles.lam[0]
    sm.__dict__["vehicle_poles"] = (lam, poles.rho[0], poles.D0[0])
    sm.__dict__["_condition"] = float(poles.condition[0])
    check_stable(lam)
    return sm


def check_stable(lam: np.ndarray) -> None:
    """Raise unless every pole is damped (asymptotic stability, for a finite N_MV).

    Parameters
    ----------
    lam : ndarray, complex
        The vehicle's poles.

    Raises
    ------
    InputError
        Naming an undamped mode, its frequency and damping ratio: the lowest
        in frequency of those whose damping ratio is not above 1e-12 (several
        modes of a vehicle without dampers have damping ratios of rounding
        size, and which of them is the least damped is a matter of rounding).
    """
    failing = lam[~(lam.real < -1e-12 * np.abs(lam))]
    if len(failing):
        worst = failing[np.argmin(np.abs(failing))]
        raise InputError(
            "vehicle",
            f"mode at {abs(worst) / (2 * np.pi):.4g} Hz with damping ratio "
            f"{-worst.real / abs(worst):.3g}",
            "every mode must be damped (asymptotically stable) for a finite N_MV",
        )


_GAP = GAP  # relative distance below which two poles count as coinciding


def _min_gap(p: np.ndarray, q: np.ndarray) -> float:
    """Smallest relative distance |p_i - q_k| / |p_i| over distinct pairs."""
    d = np.abs(p[:, None] - q[None, :]) / np.abs(p)[:, None]
    if p is q:
        np.fill_diagonal(d, np.inf)
    return float(d.min())


def residue_terms(sm: SpectralModel, V: float, A) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Poles, residues and lag sums of the weighted accelerations per axle.

    ``z_j = Σ_p r[j, p] / (s − p) · w`` for unit white noise ``w`` through the
    shaping filter, Wa·Wb and the vehicle, with the poles ``p`` of all three;
    ``U[k, p] = Σ_q r[k, q] / (−(p + q))``, so that for ``Δ >= 0``
    ``E[z_j(t + Δ) z_k(t)ᵀ] = Σ_p e^{pΔ} r[j, p] U[k, p]ᵀ``.

    Parameters
    ----------
    sm : SpectralModel
    V : float
        Speed, m/s.
    A : float, str or TrackSpectrum
        Track constant of eq. (23), rad·m, or a track with a stable spectral
        factor (:func:`railss.track.excitation.shaping_factor`).

    Returns
    -------
    p : ndarray, shape (n,)
    r, U : ndarray, shape (4, n, nc)
    """
    poles, rG, M_GG = sm.weighted_poles
    c, Oc, Or = shaping_factor(A)
    a, b = V * Oc, V * Or
    g = np.sqrt(c * V**3)
    s0 = np.array([-a, -b])
    F_at_G = g / ((poles + a) * (poles + b))
    res_F = np.array([g / (b - a), g / (a - b)])  # residues of F at -a and -b
    r = np.concatenate(
        [rG * F_at_G[None, :, None], np.transpose(sm.G(s0), (1, 0, 2)) * res_F[None, :, None]],
        axis=1,
    )
    p = np.concatenate([poles, s0])
    n = len(poles)
    M = np.empty((n + 2, n + 2), dtype=complex)
    M[:n, :n] = M_GG
    M[n:, :] = -1.0 / (s0[:, None] + p[None, :])
    M[:, n:] = M[n:, :].T
    return p, r, np.einsum("pq,kqb->kpb", M, r)


def covariance_residue(sm: SpectralModel, V: float, A) -> np.ndarray:
    """Covariance of the weighted carbody-coordinate accelerations (residue form, one speed).

    The one-speed form of :func:`covariance_batch`: it builds the residues of
    all poles, shaping filter included, for this speed and sums over the axle
    pairs; the batched form is faster for many speeds and agrees to rounding.

    Parameters
    ----------
    sm : SpectralModel
    V : float
        Speed, m/s.
    A : float, str or TrackSpectrum
        Track constant of eq. (23), rad·m, or a track with a stable spectral
        factor (:func:`railss.track.excitation.shaping_factor`).

    Returns
    -------
    ndarray, shape (nc, nc)
        ``E[y yᵀ]``; the variance at a point is ``phi Σ phiᵀ``.
    """
    poles = sm.weighted_poles[0]
    _, Oc, Or = shaping_factor(A)
    s0 = np.array([-V * Oc, -V * Or])
    if not sm.residue_form_ok or _min_gap(s0, poles) < _GAP or _min_gap(s0, s0) < _GAP:
        return covariance_lyapunov(sm, V, A)
    p, r, U = residue_terms(sm, V, A)
    j, k, lag, weight = _pair_lags(sm.vehicle, V)
    E = np.exp(lag[:, None] * p[None, :]) * weight[:, None]
    X = np.einsum("ip,ipa,ipb->ab", E, r[j], U[k]).real
    return X + X.T
