r"""Exact gradients of the comfort rows, the suspension outputs and the profile maximum.

One call, :func:`design_evaluation`, gives for a vehicle, speeds, a model, a
track and optionally a controller the values **and** the derivatives with
respect to named parameters of

* N_MV (eq. 29) and the other indices at points:
  ``dN/dθ = 6 Φ⁻¹(0.95) φ dΣ φᵀ / (2σ)`` with ``φ dΣ φᵀ`` the tangents of
  the variances at the points alone
  (:func:`railss.covariance.gradient_batch.entry_tangents` on the outputs
  mapped by φ; a power-law index ``c σ^k`` has ``k · value / σ · dσ/dθ``);
* the maximum of N_MV along the carbody: Danskin's theorem, the derivative
  at the arg-max ``x_max`` held fixed;
* the r.m.s. of the suspension outputs (:mod:`railss.covariance.suspension`);
* with a controller, the r.m.s. of each actuator force
  (:func:`railss.active.loopgrad.loop_channels`), which a force budget limits.

This is what :func:`railss.ride.comfort_index.comfort` calls for
``suspension=True``, ``profile=True`` or ``gradient=[...]``, and what an
optimiser calls directly.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..active.closedloop import closed_loop
from ..active.loopgrad import check_controller_tangents, loop_channels
from ..covariance.gradient import lyapunov_tangents, near_speeds, residue_form
from ..covariance.gradient_batch import entry_tangents, project_form
from ..covariance.profile import variance_max
from ..covariance.suspension import (
    SUSPENSION_OUTPUTS,
    load_tangent,
    passive_channels,
    static_axle_loads,
)
from ..errors import InputError
from ..model.eom import model_bending
from ..model.prepared import prepare
from ..model.sensitivity import check_parameters
from ..standards.indices import INDICES
from ..track.excitation import axle_offsets
from ..vehicle.carbody import carbody_shape, profile_grid
from ..vehicle.params import Vehicle
from .suspension_result import ProfileMaxRow, SuspensionRow

__all__ = ["DesignEvaluation", "design_evaluation", "index_exponent", "with_design"]

_K_NMV = 6 * 1.6448536269514722  # 6 Φ⁻¹(0.95), eq. (29)


@dataclass(frozen=True)
class DesignEvaluation:
    """Values and gradients of one (vehicle, model) at the speeds.

    Parameters
    ----------
    names : tuple of str
        The parameters, vehicle's then the controller's.
    speeds_kmh : ndarray, shape (S,)
    N, dN : ndarray, shapes (S, P) and (q, S, P)
        N_MV at the points and its gradient.
    index, d_index : dict of str to ndarray
        The other indices at the points, and their gradients.
    suspension : tuple of SuspensionRow
    profile : tuple of ProfileMaxRow
    force_names : tuple of str
        The actuators the controller drives (``forces=True``), else empty.
    force_rms, d_force_rms : ndarray, shapes (S, F) and (q, S, F)
        r.m.s. force of each actuator, N, and its gradient.
    variances : dict of str to ndarray
        The variances at the points, shape (S, P), by weighting (N_MV's first).
    """

    names: tuple[str, ...]
    speeds_kmh: np.ndarray
    N: np.ndarray
    dN: np.ndarray
    index: dict
    d_index: dict
    suspension: tuple
    profile: tuple
    force_names: tuple = ()
    force_rms: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    d_force_rms: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0)))
    variances: dict = field(default_factory=dict)


def index_exponent(name: str) -> float:
    """The exponent k of an index ``value = c σ^k`` (each of :data:`INDICES` is a power law).

    Parameters
    ----------
    name : str
        A name of :data:`railss.standards.indices.INDICES`.

    Returns
    -------
    float
    """
    ix = INDICES[name]
    duration = 1.0 if ix.needs_duration else None
    v1, v2, v4 = (float(ix.value(np.array(s), duration)) for s in (0.1, 0.2, 0.4))
    k, k2 = np.log2(v2 / v1), np.log2(v4 / v2)
    if not abs(k - k2) < 1e-9 * abs(k):
        raise InputError("index", name, "has no exact gradient (not a power law of the r.m.s.)")
    return float(k)


def _solve(ch, offsets, V, track, standard, P=None, full=False):
    """Σ and dΣ at each speed: the residue form, the Lyapunov form where poles meet.

    Only what is asked for is formed (:func:`railss.covariance.gradient_batch.entry_tangents`):
    by default the variances of the outputs ``P y`` (``P`` the identity if
    None), shapes (S, k) and (q, S, k); with ``full`` the whole matrices,
    (S, k, k) and (q, S, k, k).
    """
    f = residue_form(ch, standard)
    k = f.r.shape[-1] if P is None else len(P)
    fp = f if P is None else project_form(f, P)
    ia, ib = np.triu_indices(k) if full else (np.arange(k), np.arange(k))
    q, n = f.dp.shape[0], len(V)
    near = near_speeds(f, V, track)
    S, dS = np.empty((n, len(ia))), np.empty((q, n, len(ia)))
    S[~near], dS[:, ~near] = entry_tangents(fp, offsets, V[~near], track, ia, ib)
    Pm = np.eye(f.r.shape[-1]) if P is None else np.asarray(P, float)
    for i in np.flatnonzero(near):
        if q:
            Si, dSi = lyapunov_tangents(ch, offsets, float(V[i]), track, standard)
        else:  # no parameters: the plain Lyapunov form (one copy of the chain)
            zero = [np.zeros((1, *a.shape)) for a in (ch.A, ch.B, ch.C, ch.D)]
            plain = ch._replace(dA=zero[0], dB=zero[1], dC=zero[2], dD=zero[3])
            Si, dSi = lyapunov_tangents(plain, offsets, float(V[i]), track, standard)[0], None
        S[i] = (Pm @ Si @ Pm.T)[ia, ib]
        if q:
            dS[:, i] = (Pm @ dSi @ Pm.T)[:, ia, ib]
    bad = ~np.isfinite(S).all(axis=1) | ~np.isfinite(dS).all(axis=(0, 2))
    if bad.any():
        v = 3.6 * V[int(np.argmax(bad))]
        raise InputError("vehicle", "parameters", f"give a non-finite covariance at {v:g} km/h")
    if not full:
        return S, dS
    Sf, dSf = np.empty((n, k, k)), np.empty((q, n, k, k))
    Sf[:, ia, ib], Sf[:, ib, ia] = S, S
    dSf[..., ia, ib], dSf[..., ib, ia] = dS, dS
    return Sf, dSf


def _check_positive(var: np.ndarray, speeds_kmh, controller) -> None:
    """A variance at a point that rounding made zero or negative has no gradient: an error."""
    bad = ~(var > 0)
    if bad.any():
        v = float(np.asarray(speeds_kmh, dtype=float)[np.argmax(bad.any(axis=1))])
        rule = (
            f"leaves a weighted acceleration with no variance at {v:g} km/h (zero or below, "
            "by rounding): its N_MV has no gradient there"
        )
        if controller is not None:
            raise InputError(
                "controller", "the loop", rule + "; a feedback this strong is too stiff"
            )
        raise InputError("vehicle", "parameters", rule)


def design_evaluation(
    vehicle: Vehicle,
    model: str,
    speeds_kmh: Sequence[float],
    track,
    *,
    x=(),
    gradient: Sequence[str] | None = None,
    standard: str = "en12299",
    indices: Sequence[str] = ("nmv",),
    duration: float | None = None,
    controller=None,
    controller_gradient: Mapping | None = None,
    suspension: bool = False,
    profile: bool = False,
    forces: bool = False,
) -> DesignEvaluation:
    """Values and exact gradients for one vehicle and model at many speeds (one call).

    Parameters
    ----------
    vehicle : Vehicle
    model : {'flexible', 'rigid'}
    speeds_kmh : sequence of float
        Checked speeds, km/h.
    track : str, float or TrackSpectrum
        A track with a rational spectral factor (eq. 23 form).
    x : sequence of float
        Points on the carbody, m from the front end.
    gradient : sequence of str, optional
        Vehicle parameters (:data:`railss.model.sensitivity.PARAMETERS`).
    standard : str
        Weighting of N_MV.
    indices : sequence of str
        Other indices at the points (with their own weightings).
    duration : float, optional
        Run length of ``vdv``.
    controller : control.StateSpace or TransferFunction, optional
        In the loop (:func:`railss.active.closedloop.closed_loop`).
    controller_gradient : mapping, optional
        ``{name: (dA_k, dB_k, dC_k, dD_k)}``: derivatives of the controller's
        realization with respect to its own parameters (a parametrised family).
    suspension, profile : bool
        Also the suspension outputs, and the maximum of N_MV along the carbody.
    forces : bool
        Also the r.m.s. force of each actuator the controller drives, with
        its gradient (needs a controller).

    Returns
    -------
    DesignEvaluation
    """
    names = check_parameters(gradient) if gradient else ()
    if controller is None and controller_gradient:
        raise InputError("controller_gradient", list(controller_gradient), "needs a controller")
    if controller is None and forces:
        raise InputError("forces", forces, "needs a controller (the forces are its outputs)")
    nb = model_bending(model, vehicle)
    V = np.asarray(speeds_kmh, float) / 3.6
    offsets = axle_offsets(vehicle)
    if controller is None:
        build, knames = (lambda w: passive_channels(vehicle, model, names)[:2]), ()
    else:
        cl0 = closed_loop(vehicle, model, controller, standard=standard)
        knames = tuple(check_controller_tangents(cl0, controller_gradient or {}))

        def build(w):
            cl = closed_loop(vehicle, model, controller, standard=w)
            return loop_channels(cl, names, controller_gradient, forces=forces)

    all_names = (*names, *knames)
    phi = carbody_shape(vehicle, np.asarray(x, float), nb) if len(x) else np.zeros((0, 2 + nb))
    weightings = dict.fromkeys([standard, *(INDICES[n].weighting for n in indices if n != "nmv")])
    var, dvar, Sig = {}, {}, {}
    susp_ch = force_ch = None
    for w in weightings:
        acc, susp_ch, *rest = build(w)
        force_ch = rest[0] if rest else None
        if profile and w == standard:  # the whole matrix: the profile's arg-max and Danskin
            S, dS = _solve(acc, offsets, V, track, w, full=True)
            Sig[w] = (S, dS)
            form = (phi[:, :, None] * phi[:, None, :]).reshape(len(phi), phi.shape[1] ** 2).T
            var[w] = S.reshape(len(V), -1) @ form
            dvar[w] = dS.reshape(dS.shape[0], len(V), S.shape[1] * S.shape[2]) @ form
        else:  # the variances at the points alone
            var[w], dvar[w] = _solve(acc, offsets, V, track, w, P=phi)
        _check_positive(var[w], speeds_kmh, controller)
    sigma = np.sqrt(var[standard])
    N, dN = _K_NMV * sigma, _K_NMV * dvar[standard] / (2 * sigma)
    index, d_index = {}, {}
    for n in indices:
        if n == "nmv":
            continue
        w = INDICES[n].weighting
        s = np.sqrt(var[w])
        index[n] = np.asarray(INDICES[n].value(s, duration))
        d_index[n] = index_exponent(n) * index[n] / s * dvar[w] / (2 * s)
    kmh = [float(v) for v in speeds_kmh]
    prof = _profile_rows(vehicle, nb, model, kmh, *Sig[standard], all_names) if profile else ()
    susp = (
        _suspension_rows(vehicle, model, kmh, susp_ch, offsets, V, track, all_names)
        if suspension
        else ()
    )
    ev = DesignEvaluation(all_names, np.array(kmh), N, dN, index, d_index, susp, prof)
    ev = replace(ev, variances=var)
    if force_ch is None:
        return ev
    S, dvar = _solve(force_ch, offsets, V, track, None)  # (S, F), (q, S, F)
    rms = np.sqrt(S)
    # a force that is zero (a zero gain) has a zero variance gradient too: 0 there
    drms = np.divide(dvar, 2 * rms, out=np.zeros_like(dvar), where=rms > 0)
    return replace(ev, force_names=cl0.actuators, force_rms=rms, d_force_rms=drms)


def _profile_rows(vehicle, nb, model, kmh, S, dS, names) -> tuple:
    x = profile_grid(vehicle, 265)
    _, x_max, f_max = variance_max(prepare(vehicle, model), S, x)
    phi = carbody_shape(vehicle, x_max, nb)  # (S, nc): each speed's own arg-max
    N_max = _K_NMV * np.sqrt(f_max)
    dN = _K_NMV * np.einsum("sa,isab,sb->is", phi, dS, phi) / (2 * np.sqrt(f_max))
    return tuple(
        ProfileMaxRow(
            v,
            model,
            float(x_max[i]),
            float(N_max[i]),
            {n: float(dN[k, i]) for k, n in enumerate(names)},
        )
        for i, v in enumerate(kmh)
    )


def _suspension_rows(vehicle, model, kmh, ch, offsets, V, track, names) -> tuple:
    var, dvar = _solve(ch, offsets, V, track, None)  # the diagonal alone
    rms = np.sqrt(var)  # (S, 10)
    drms = dvar / (2 * rms)  # (q, S, 10)
    load = static_axle_loads(vehicle)
    dload = np.array([load_tangent(n)(vehicle) for n in names]).reshape(-1, 4)
    ratio = rms[:, 6:10] / load
    dratio = drms[:, :, 6:10] / load - ratio[None] * (dload / load)[:, None, :]
    rms = np.concatenate([rms, ratio], axis=1)
    drms = np.concatenate([drms, dratio], axis=2)
    rms, drms = rms.tolist(), np.moveaxis(drms, 0, -1).tolist()  # Python floats, [speed][output]
    return tuple(
        SuspensionRow(v, model, name, rms[i][o], unit, dict(zip(names, drms[i][o], strict=True)))
        for i, v in enumerate(kmh)
        for o, (name, unit) in enumerate(SUSPENSION_OUTPUTS)
    )


def with_design(result, vehicle, models, speeds, points, spec, standard, *design, rows_of=None):
    """A comfort result with gradients on its rows and the suspension and profile rows added.

    Parameters
    ----------
    result : ComfortResult
        Of :func:`railss.ride.comfort_index.comfort` for these arguments, or,
        with ``rows_of``, one without value arrays (its method, track and indices).
    vehicle, models, speeds, points, spec, standard
        The checked arguments of that call.
    *design
        ``suspension, profile, gradient, controller, controller_gradient``.
    rows_of : callable, optional
        ``rows_of(model, variances) -> dict of str to ndarray``: the value
        columns of one model, shape (S, P) each, made from
        :attr:`DesignEvaluation.variances` (the variances that the gradients
        are computed with), so that the values are computed once.

    Returns
    -------
    ComfortResult
    """
    suspension, profile, gradient, controller, controller_gradient = design
    if spec.method != "covariance":
        rule = "has no rational spectral factor: suspension outputs and gradients need one"
        raise InputError("track", spec.name, rule)
    xs = [float(p[1]) for p in points]
    dN, d_index, susp, prof, names, columns = [], {}, [], [], (), {}
    for model in models:
        ev = design_evaluation(
            vehicle, model, speeds, spec, x=xs, gradient=gradient, standard=standard,
            indices=result.indices, duration=result.duration, controller=controller,
            controller_gradient=controller_gradient, suspension=suspension, profile=profile,
        )  # fmt: skip
        if rows_of is not None:
            for var in ev.variances.values():
                bad = ~(np.isfinite(var) & (var >= 0)).all(axis=1)
                if bad.any():
                    rule = f"give a non-finite N_MV at {speeds[int(np.argmax(bad))]:g} km/h"
                    raise InputError("vehicle", "parameters", rule)
            columns[model] = rows_of(model, ev.variances)
        names = ev.names
        dN.append(ev.dN)
        for ix, d in ev.d_index.items():
            d_index.setdefault(INDICES[ix].column, []).append(d)
        susp += ev.suspension
        prof += ev.profile
    grads = {"N_MV": np.stack(dN, axis=1)} | {c: np.stack(d, axis=1) for c, d in d_index.items()}
    values = {} if rows_of is None else {"data": _stacked(columns, models)}
    return replace(
        result, **values, gradient_names=names, gradients=grads if names else {},
        suspension=tuple(susp), profile=tuple(prof),
    )  # fmt: skip


def _stacked(columns: dict, models) -> dict:
    """The value arrays (M, S, P) from the columns of each model (``columns[model]``)."""
    return {c: np.stack([columns[m][c] for m in models]) for c in columns[models[0]]}
