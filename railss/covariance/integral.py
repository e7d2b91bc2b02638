"""The direct, error-controlled frequency integral of eq. (29): the reference for Σ.

Integrates the spectral density with the delay factors ``exp(i ω tau_j)``
and a direct solve of ``(K + iωC − ω²M) q = (R + iωP) η`` at each frequency,
by adaptive vectorized Gauss-Kronrod (7, 15); see :func:`covariance_integral`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..standards.weighting import wab_response
from ..track.excitation import axle_offsets, temporal_density, wave_numbers
from ..track.standard import track_spectrum
from .spectral import SpectralModel

__all__ = ["BUDGET_BYTES", "covariance_integral"]

BUDGET_BYTES = 256 * 2**20
"""Budget of the working arrays of one batch of frequencies, bytes (256 MiB)."""

OMEGA_MAX = 2 * np.pi * 20_000.0
"""Largest pole magnitude the direct integral takes, rad/s (20 kHz, four times the tail's start)."""

ZETA_MIN = 1e-6
"""Smallest damping ratio of a pole the direct integral takes."""

_PANELS = 4096  # at most this many panels per batch (61 440 frequencies)
_XK, _WK, _WG = None, None, None


def _kronrod():
    global _XK, _WK, _WG
    if _XK is None:
        # Gauss-Kronrod 7-15 nodes and weights on [-1, 1]
        xk = np.array(
            [
                0.991455371120812639206854697526329,
                0.949107912342758524526189684047851,
                0.864864423359769072789712788640926,
                0.741531185599394439863864773280788,
                0.586087235467691130294144845693013,
                0.405845151377397166906606412076961,
                0.207784955007898467600689403773245,
                0.0,
            ]
        )
        wk = np.array(
            [
                0.022935322010529224963732008058970,
                0.063092092629978553290700663189204,
                0.104790010322250183839876322541518,
                0.140653259715525918745189590510238,
                0.169004726639267902826583426598550,
                0.190350578064785409913256402421014,
                0.204432940075298892414161999234649,
                0.209482141084727828012999174891714,
            ]
        )
        wg = np.array(
            [
                0.129484966168869693270611432679082,
                0.279705391489276667901467771423780,
                0.381830050505118944950369775488975,
                0.417959183673469387755102040816327,
            ]
        )
        _XK = np.concatenate([-xk[:-1], xk[::-1]])
        _WK = np.concatenate([wk[:-1], wk[::-1]])
        g = np.zeros(15)
        g[[1, 3, 5, 7, 9, 11, 13]] = np.concatenate([wg[:-1], wg[::-1]])
        _WG = g
    return _XK, _WK, _WG


def _batch(n_dof: int, m: int) -> int:
    """Frequencies per batch: the solves (``n_dof²``) and the spectral matrices (``m²``)
    of a batch stay under :data:`BUDGET_BYTES`."""
    per = 16 * (6 * n_dof * n_dof + 3 * m * m + 8 * n_dof)
    return int(np.clip(BUDGET_BYTES // per // 15, 16, _PANELS)) * 15


def _integrand(sm: SpectralModel, V: float, A, omega: np.ndarray, response=None) -> np.ndarray:
    """(1/π) Re of the spectral matrix of y at ω: shape (len(ω), m, m)."""
    tau = axle_offsets(sm.vehicle) / V
    h = None
    chunk = min(4096, _batch(sm.eom.n_dof, 0))
    for i in range(0, len(omega), chunk):  # chunks keep the batched solves in cache
        w = omega[i : i + chunk]
        if response is None:  # displacement per axle (weighted accelerations below)
            q = sm.eom.frequency_response(w)[:, : sm.n_carbody, :]
            y = -(w**2)[:, None] * np.einsum("ncj,nj->nc", q, np.exp(1j * w[:, None] * tau))
        else:  # (N, m, 4): the signals per unit axle input, weighting included
            y = np.einsum("ncj,nj->nc", response(w), np.exp(1j * w[:, None] * tau))
        if h is None:
            h = np.empty((len(omega), y.shape[1]), dtype=complex)
        h[i : i + chunk] = y
    scale = temporal_density(A, omega, V) / np.pi
    if response is None:
        scale = scale * np.abs(wab_response(1j * omega, sm.standard)) ** 2
    return scale[:, None, None] * np.real(h[:, :, None] * np.conj(h[:, None, :]))


def _other_method(A) -> str:
    if A.method == "covariance":
        return "use the covariance method (--method covariance), which is exact there"
    return f"the direct integral is the only method for {A.name} (no stable spectral factor)"


def _check_poles(sm, V: float, A) -> None:
    """Refuse, before integrating, poles the direct integral cannot resolve (see the rules)."""
    lam = np.asarray(sm.vehicle_poles[0])
    subject = getattr(sm, "subject", "vehicle")
    name = "controller" if subject == "closed-loop" else "vehicle"  # what the CLI maps
    where = {
        "vehicle": " (a carbody mode of --modes, or the vehicle's parameters)",
        "closed-loop": " (the loop of --controller or --skyhook)",
    }.get(subject, "")
    mag = np.abs(lam)
    zeta = -lam.real / np.where(mag > 0, mag, 1.0)
    if mag.size and mag.max() > OMEGA_MAX:
        p = lam[np.argmax(mag)]
        raise InputError(
            name,
            f"{subject} pole {p.real:.4g}{p.imag:+.4g}j",
            f"|s| = {abs(p):.3g} rad/s is above {OMEGA_MAX:.3g} rad/s (20 kHz), far outside "
            f"the band the direct integral resolves (a stiff system: a very large gain){where}; "
            + _other_method(A),
        )
    if mag.size and zeta.min() < ZETA_MIN:
        p = lam[np.argmin(zeta)]
        raise InputError(
            name,
            f"{subject} pole {p.real:.4g}{p.imag:+.4g}j",
            f"damping ratio {-p.real / abs(p):.3g} is below {ZETA_MIN:g}: the resonance is too "
            f"narrow for the direct integral to resolve to its tolerance{where}; "
            + _other_method(A),
        )


def covariance_integral(
    sm: SpectralModel,
    V: float,
    A,
    *,
    rtol: float = 1e-10,
    max_intervals: int = 300_000,
    response=None,
) -> tuple[np.ndarray, float]:
    """Covariance by the direct frequency integral of eq. (29), error-controlled.

    Adaptive Gauss-Kronrod (7, 15) over [0, ∞) of ``G(ω) = S(ω/V)/V`` over
    the track's band (:func:`railss.track.excitation.temporal_density`): the
    initial panels resolve every resonance, the track-spectrum corners, band
    edges and bins (:func:`railss.track.excitation.wave_numbers`, times V) and (below 400 Hz) each
    period of the slowest delay factor ``exp(i ω 2(a_c + a_b)/V)``, which
    is seconds long at low speed.  Panels whose Gauss-Kronrod difference is
    larger than their share of ``rtol`` are halved until the summed estimate
    meets it.  The tail above 5 kHz is mapped onto a finite panel (its
    Gauss-Kronrod difference is part of the error estimate).  Panels are
    evaluated in batches sized so that a batch's working arrays (the solves
    at its frequencies and the spectral matrices) stay under
    :data:`BUDGET_BYTES` (256 MiB); a controller's own response ``K(iω)``
    has the same budget (:mod:`railss.active.kfreq`), whatever its order.

    Parameters
    ----------
    sm : SpectralModel
    V : float
        Speed, m/s.
    A : float, str or TrackSpectrum
        Track constant of eq. (23), rad·m, or any track of
        :func:`railss.track.spectra.track_spectrum` (the FRA spectra, a measured
        estimate, ...).
    rtol : float
        Relative error goal (entry by entry, see ``error``).
    max_intervals : int
        Largest number of panels before the speed is refused.
    response : callable, optional
        ``response(omega)``, shape ``(len(omega), m, 4)``: other signals per
        unit displacement of each axle, weighting included (the closed loop's
        weighted accelerations and actuator signals,
        :func:`railss.active.loopint.loop_integrals`); ``sm`` then gives only the
        vehicle and the poles.  By default the Wa·Wb-weighted carbody
        accelerations of ``sm``.

    Raises
    ------
    InputError
        A pole faster than :data:`OMEGA_MAX` (20 kHz: a stiff loop, such as a
        skyhook of 1e10 N·s/m or more) or with a damping ratio below
        :data:`ZETA_MIN` (a nearly undamped mode), refused before integrating;
        a refinement that does not converge within ``max_intervals`` panels.
        Each is named ``controller`` in closed loop and ``vehicle`` otherwise
        (the command line names the option that gave the controller).
        The speed is so low that more than ``max_intervals`` panels would be
        needed (below about 0.15 km/h for the Table 1 vehicle); the covariance
        method has no such limit.

    Returns
    -------
    cov : ndarray, shape (nc, nc), or (m, m) with ``response``
    error : float
        The estimated relative error (normalised entry by entry with
        ``sqrt(Σ_aa Σ_bb)``).
    """
    xk, wk, wg = _kronrod()
    A = track_spectrum(A)
    _check_poles(sm, V, A)
    corners = V * wave_numbers(A)
    lam = sm.vehicle_poles[0]
    lam = lam[lam.imag > 0]
    span = 2 * (sm.vehicle.a_c + sm.vehicle.a_b) / V
    w_top = 2 * np.pi * 5000.0
    features = [*corners, *np.abs(lam)]
    pts = [0.0, w_top, *np.geomspace(1e-3 * corners[0], w_top, 400)]
    for wn, width in zip(np.abs(lam), -lam.real, strict=True):
        pts += list(wn + width * np.array([-8, -4, -2, -1, -0.5, 0, 0.5, 1, 2, 4, 8]))
    pts += features
    pts = np.unique(np.clip(pts, 0.0, w_top))
    band = 2 * np.pi * 400.0
    step = 2 * np.pi / span  # one period of the slowest delay factor per panel
    extra = np.arange(0.0, band, step)
    pts = np.unique(np.concatenate([pts, extra]))
    lo, hi = pts[:-1], pts[1:]
    keep = hi > lo
    lo, hi = lo[keep], hi[keep]
    if len(lo) > max_intervals:
        raise InputError(
            "speed",
            round(V * 3.6, 6),
            f"is too low for the direct integral ({len(lo)} panels > {max_intervals}); "
            + (
                "use the covariance method"
                if A.method == "covariance"
                else f"the only method for {A.name} (no stable spectral factor)"
            ),
        )
    nc = sm.n_carbody if response is None else response(np.ones(1)).shape[1]

    per_batch = _batch(sm.eom.n_dof, nc) // 15

    def panel(lo, hi):
        K = np.empty((len(lo), nc, nc))
        G = np.empty_like(K)
        for i in range(0, len(lo), per_batch):
            sl = slice(i, i + per_batch)
            mid, half = (lo[sl] + hi[sl]) / 2, (hi[sl] - lo[sl]) / 2
            omega = (mid[:, None] + half[:, None] * xk[None, :]).ravel()
            f = _integrand(sm, V, A, omega, response).reshape(len(mid), 15, nc, nc)
            K[sl] = np.einsum("k,pkab->pab", wk, f) * half[:, None, None]
            G[sl] = np.einsum("k,pkab->pab", wg, f) * half[:, None, None]
        return K, np.abs(K - G)

    def tail():
        # ∫_{w_top}^∞ f dω with ω = w_top / t, t ∈ (0, 1]
        t = (xk + 1) / 2
        omega = w_top / t
        f = _integrand(sm, V, A, omega, response) * (w_top / t**2)[:, None, None]
        K, G = np.einsum("k,kab->ab", wk, f) / 2, np.einsum("k,kab->ab", wg, f) / 2
        return K, np.abs(K - G)

    done = np.zeros((nc, nc))
    total_tail, done_err = tail()
    while True:
        K, err = panel(lo, hi)
        total = done + K.sum(axis=0) + total_tail
        d = np.sqrt(np.abs(np.diag(total)))
        norm = np.outer(d, d)
        norm[norm == 0] = 1.0
        rel = (err / norm).max(axis=(1, 2))
        width = (hi - lo) / w_top
        good = rel <= rtol * np.maximum(width, 1e-6) * 0.5
        done += K[good].sum(axis=0)
        done_err += err[good].sum(axis=0)
        if good.all():
            break
        lo, hi = lo[~good], hi[~good]
        mid = (lo + hi) / 2
        lo, hi = np.concatenate([lo, mid]), np.concatenate([mid, hi])
        if len(lo) > max_intervals:
            raise InputError(
                "controller" if getattr(sm, "subject", "vehicle") == "closed-loop" else "vehicle",
                "the direct integral",
                f"did not reach rtol = {rtol:g} within {max_intervals} panels; " + _other_method(A),
            )
    total = done + total_tail
    d = np.sqrt(np.abs(np.diag(total)))
    norm = np.outer(d, d)
    norm[norm == 0] = 1.0
    return (total + total.T) / 2, float((done_err / norm).max())
