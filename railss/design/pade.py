"""Rational models with the axle delays replaced by Padé approximants.

Two of them, both approximations (the exact methods keep the delays exact):

* for users who want one LTI object, :func:`pade_system`: the input is the
  irregularity under the leading axle, ``u(t) = eta_1(t)``; axle j sees
  ``u(t - d_j)`` with ``d_j = (tau_1 - tau_j)`` (0, 2a_b, 2a_c, 2(a_c + a_b)
  over V), and each delay ``exp(-s d_j)`` is replaced by a Padé approximant of
  the chosen order; :func:`pade_n_mv` gives its N_MV so that the error can be
  measured against the exact methods (docs/comfort.rst has a table);
* for controller synthesis, :func:`design_plant`: white track noise through
  the shaping filter (eq. 25), the same approximants, the vehicle with its
  actuators and sensors (:mod:`railss.active.plant`) and Wa·Wb (eqs. 27-28) on the
  carbody accelerations, with performance and measured outputs.

An approximant of order n is good only while ``ω d`` stays below about
``1.5 n``, and at low speed ``2(a_c + a_b)/V`` is seconds long.
"""

from __future__ import annotations

import itertools
import math
from numbers import Integral, Real

import control as ct
import numpy as np
import scipy.linalg

from ..active.plant import PlantMatrices, plant_matrices
from ..covariance.spectral import spectral_model
from ..errors import InputError
from ..model.statespace import point_signal
from ..realvalue import finite_real
from ..ride.comfort_index import n_mv
from ..standards.weighting import check_standard, wab_abcd
from ..track.excitation import axle_offsets, shaping_matrices
from ..track.spectra import check_speed
from ..vehicle.argument import as_vehicle
from ..vehicle.carbody import carbody_points, carbody_shape
from ..vehicle.params import Vehicle

__all__ = ["design_plant", "design_plant_matrices", "pade_abcd", "pade_n_mv", "pade_system"]


def _check_order(order, name: str = "order") -> int:
    rule = "must be a whole number from 1 to 10"
    if isinstance(order, bool) or not isinstance(order, Real):
        raise InputError(name, order, rule)
    if not (isinstance(order, Integral) or float(order).is_integer()) or not 1 <= order <= 10:
        raise InputError(name, order, rule)  # NaN and ±inf are not whole
    return int(order)


def pade_abcd(delay: float, order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A well-conditioned realization of the [n/n] Padé approximant of exp(-s delay).

    ``P(s) = Q(-s d)/Q(s d)`` with ``Q(z) = Σ_k (2n-k)! n! / ((2n)! k! (n-k)!) z^k``
    is all-pass: with ``p_i`` the roots of ``Q(s d)``,
    ``P(s) = (-1)^n Π_i (s + p_i)/(s - p_i)``.  It is realized as a cascade of
    all-pass sections, one per real pole and one per complex pair (each of gain
    1 at every frequency), so that no large terms cancel: a partial-fraction
    form has residues up to 1e6 at order 10, which costs a Lyapunov solve
    three digits.

    Parameters
    ----------
    delay : float
        The delay d >= 0, s; zero gives the identity (no states).
    order : int
        n, from 1 to 10.

    Returns
    -------
    A : ndarray, shape (n, n)
    B : ndarray, shape (n, 1)
    C : ndarray, shape (1, n)
    D : ndarray, shape (1, 1)
        ``(-1)^n``, the approximant at infinite frequency.
    """
    n = _check_order(order)
    if delay == 0:
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.ones((1, 1))
    f = math.factorial
    c = np.array([f(2 * n - i) * f(n) / (f(2 * n) * f(i) * f(n - i)) for i in range(n + 1)])
    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = np.array([[(-1.0) ** n]])
    for p in np.roots(c[::-1]) / delay:  # poles, rad/s
        if p.imag < -1e-12 * abs(p):
            continue
        if abs(p.imag) <= 1e-12 * abs(p):  # (s + p)/(s - p) = 1 + 2p/(s - p)
            g = math.sqrt(2 * abs(p.real))
            a2, b2, c2 = np.array([[p.real]]), np.array([[g]]), np.array([[-g]])
        else:  # (s² + 2αs + ω²)/(s² - 2αs + ω²) = 1 + 4αs/(s² - 2αs + ω²)
            alpha, w0 = p.real, abs(p)
            g = 2 * math.sqrt(abs(alpha))
            a2 = np.array([[0.0, w0], [-w0, 2 * alpha]])
            b2, c2 = np.array([[0.0], [g]]), np.array([[0.0, -g]])
        # series connection: (A, B, C, D) then the section (a2, b2, c2, 1)
        m, m2 = A.shape[0], a2.shape[0]
        A = np.block([[A, np.zeros((m, m2))], [b2 @ C, a2]])
        B = np.vstack([B, b2 @ D])
        C = np.hstack([C, c2])
    return A, B, C, D


def _abcd(vehicle: Vehicle, speed_kmh: float, model: str, order: int, xs: np.ndarray):
    V = check_speed(speed_kmh) / 3.6
    _check_order(order)
    sm = spectral_model(vehicle, model)
    A_v, B_v, C_v, D_v = sm.state_space  # carbody accelerations per axle displacement
    phi = carbody_shape(vehicle, xs, sm.n_carbody - 2)
    offsets = axle_offsets(vehicle)
    parts = [pade_abcd((offsets[0] - offsets[j]) / V, order) for j in range(4)]
    npd = [p[0].shape[0] for p in parts]
    n_p, nv = sum(npd), A_v.shape[0]
    A = np.zeros((n_p + nv, n_p + nv))
    B = np.zeros((n_p + nv, 1))
    Ceta = np.zeros((4, n_p + nv))  # eta_j = Ceta x + Deta u
    Deta = np.zeros((4, 1))
    i = 0
    for j, (a, b, c, d) in enumerate(parts):
        A[i : i + npd[j], i : i + npd[j]] = a
        B[i : i + npd[j]] = b
        Ceta[j, i : i + npd[j]] = c[0]
        Deta[j] = d[0]
        i += npd[j]
    A[n_p:, n_p:] = A_v
    A[n_p:, :] += B_v @ Ceta
    B[n_p:] += B_v @ Deta
    C = phi @ (np.hstack([np.zeros((C_v.shape[0], n_p)), C_v]) + D_v @ Ceta)
    D = phi @ D_v @ Deta
    return A, B, C, D


def pade_system(
    vehicle: Vehicle | None = None,
    speed_kmh: float = 250.0,
    *,
    model: str = "flexible",
    order: int = 8,
    at=None,
    x=None,
) -> ct.StateSpace:
    """Carbody accelerations per irregularity under the leading axle, delays by Padé.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speed_kmh : float
        Vehicle speed, km/h.
    model : {'flexible', 'rigid'}
    order : int
        Order of the Padé approximants, 1 to 10.
    at : iterable of str, optional
        Named points (``front``, ``centre``, ``rear``).
    x : iterable of float, optional
        Positions from the front end, m.  With neither ``at`` nor ``x`` the
        three named points are used.

    Returns
    -------
    control.StateSpace
        Input ``eta1`` (m), outputs ``acc_<point>`` (m/s²).
    """
    vehicle = as_vehicle(vehicle)
    points = carbody_points(vehicle, at, x)
    A, B, C, D = _abcd(vehicle, speed_kmh, model, order, np.array([p[1] for p in points]))
    return ct.ss(
        A, B, C, D, inputs=["eta1"], outputs=[f"acc_{point_signal(p[0])}" for p in points],
        name=f"railss_pade{order}",
    )  # fmt: skip


def pade_n_mv(
    vehicle: Vehicle | None = None,
    speed_kmh: float = 250.0,
    *,
    model: str = "flexible",
    order: int = 8,
    at=None,
    x=None,
    track="poor",
) -> np.ndarray:
    """N_MV at the points from the Padé model (Lyapunov solve of the whole chain).

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speed_kmh : float
        Vehicle speed, km/h.
    model : {'flexible', 'rigid'}
    order : int
        Order of the Padé approximants, 1 to 10.
    at : iterable of str, optional
        Named points (``front``, ``centre``, ``rear``).
    x : iterable of float, optional
        Positions from the front end, m.
    track : {'poor', 'good'} or float
        Track quality or the constant A of eq. (23), rad·m.

    Returns
    -------
    ndarray
        N_MV (eq. 29) per point, with the Padé error (not the exact value).
    """
    vehicle = as_vehicle(vehicle)
    points = carbody_points(vehicle, at, x)
    A_p, B_p, C_p, D_p = _abcd(vehicle, speed_kmh, model, order, np.array([p[1] for p in points]))
    Af, Bf = shaping_matrices(track, speed_kmh / 3.6)
    Cf = np.eye(2)
    Aw, Bw, Cw, _ = wab_abcd()
    out = []
    for k in range(C_p.shape[0]):
        nf, npd, nw = Af.shape[0], A_p.shape[0], Aw.shape[0]
        n = nf + npd + nw
        A = np.zeros((n, n))
        A[:nf, :nf] = Af
        A[nf : nf + npd, :nf] = B_p @ Cf[:1]
        A[nf : nf + npd, nf : nf + npd] = A_p
        A[nf + npd :, :nf] = Bw @ (D_p[k : k + 1] @ Cf[:1])
        A[nf + npd :, nf : nf + npd] = Bw @ C_p[k : k + 1]
        A[nf + npd :, nf + npd :] = Aw
        B = np.zeros((n, 1))
        B[:nf] = Bf
        C = np.zeros((1, n))
        C[0, nf + npd :] = Cw[0]
        Q = B @ B.T
        P = scipy.linalg.solve_continuous_lyapunov(A, -Q)
        out.append(float(n_mv((C @ P @ C.T)[0, 0])))
    return np.array(out)


def _weights(name: str, value, signals: tuple[str, ...], unit: str) -> np.ndarray:
    rho = np.atleast_1d(np.asarray(value, dtype=object)).ravel()
    if rho.size == 1:
        rho = np.repeat(rho, len(signals))
    if rho.size != len(signals):
        raise InputError(name, value, f"must be one number or one per signal ({len(signals)})")
    out = []
    for r in rho:
        try:
            out.append(finite_real(name, r, error=InputError))
        except InputError:
            out.append(math.nan)
        if not out[-1] > 0:
            raise InputError(name, r, f"must be a finite number > 0, {unit}")
    return np.array(out)


def _check_weighting(standard) -> str:
    """The weighting of the design plant, an error naming ``standard`` if unknown."""
    try:
        return check_standard(standard)
    except InputError as err:
        raise InputError("standard", standard, err.rule) from None


def design_plant_matrices(
    vehicle: Vehicle | None = None,
    speed_kmh: float = 250.0,
    model: str = "flexible",
    *,
    at=None,
    x=None,
    pade_order: int = 8,
    track="poor",
    actuators_x=(),
    force_weight=1e-4,
    n_bending: int | None = None,
    standard: str = "en12299",
    sensor_noise=None,
    full_state: bool = False,
    actuator=None,
) -> PlantMatrices:
    """The design plant of :func:`design_plant` as arrays (the numeric core).

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speed_kmh : float
        Vehicle speed, km/h.
    model : {'flexible', 'rigid'}
    at : iterable of str, optional
        Named points (``front``, ``centre``, ``rear``) of the weighted and the
        measured signals.
    x : iterable of float, optional
        Positions from the front end, m.  With neither ``at`` nor ``x`` the
        three named points are used.
    pade_order : int
        Order of the Padé approximants of the axle delays, a whole number
        from 1 to 10.
    track : {'poor', 'good'} or float
        Track quality or the constant A of eq. (23), rad·m.
    actuators_x : iterable of float
        Positions of carbody point actuators, m from the front end.
    force_weight : float or sequence of float
        Weight ρ of each actuator force in the performance output, (m/s²)/N:
        ``z_F = ρ F``.  One number for all actuators, or one per actuator;
        each finite and > 0.
    n_bending : int, optional
        Flexible carbody modes; the vehicle's carbody by default.
    standard : {'en12299', 'iso2631-4', 'iso2631-1', 'sperling'}
        The weighting of the accelerations (:data:`railss.standards.weighting.STANDARDS`;
        ``iso2631`` is ``iso2631-4``): a Wa·Wb variant, 8 states per point, or
        Sperling's B_z, 3.
    sensor_noise : float or sequence of float, optional
        Add a noise input ``n_<signal>`` to every measured signal, scaled by
        this (one number, or one per measured signal, in its unit per unit
        white noise; each finite and > 0), as H2 synthesis needs (``D21`` of
        full row rank).
    full_state : bool
        Output the states first (``C = I``, ``D = 0``), as
        :func:`control.create_statefbk_iosystem` needs for full-state feedback.
    actuator : None, float, Actuator or LTI system, optional
        Actuator dynamics (:mod:`railss.active.actuator`): the force inputs
        become commands through the actuator states, and ``z_F = ρ u``
        weighs the command.

    Returns
    -------
    PlantMatrices
    """
    vehicle = as_vehicle(vehicle)
    V = check_speed(speed_kmh) / 3.6
    order = _check_order(pade_order, "pade_order")
    pl = plant_matrices(
        vehicle, model, at=at, x=x, actuators_x=actuators_x, n_bending=n_bending,
        actuator=actuator,
    )  # fmt: skip
    forces = pl.inputs[8:]
    rho = _weights("force_weight", force_weight, forces, "(m/s²)/N")
    points = [point_signal(p[0]) for p in carbody_points(vehicle, at, x)]
    acc_rows = [pl.outputs.index(f"acc_{p}") for p in points]
    Af, Bw = shaping_matrices(track, V)  # states [eta1, eta1_dot]
    Aw, Bwab, Cwab, Dwab = wab_abcd(_check_weighting(standard))
    nw = Aw.shape[0]  # 8 for Wa·Wb, 3 for Sperling's B_z
    offsets = axle_offsets(vehicle)
    parts = [pade_abcd((offsets[0] - offsets[j]) / V, order) for j in range(4)]

    sizes = [2, *(p[0].shape[0] for p in parts), pl.A.shape[0], *(nw for _ in points)]
    starts = np.concatenate([[0], np.cumsum(sizes)])
    N, nu = int(starts[-1]), len(forces)
    blocks = [slice(int(a), int(b)) for a, b in itertools.pairwise(starts)]
    sf, sp, sv, sw = blocks[0], blocks[1:5], blocks[5], blocks[6:]
    A = np.zeros((N, N))
    B = np.zeros((N, 1 + nu))
    A[sf, sf] = Af
    B[sf, :1] = Bw
    E = np.zeros((8, N))  # [eta_j; eta_j_dot] = E X, no feedthrough (eq. 25 has degree 2)
    for j, (a, b, c, d) in enumerate(parts):
        A[sp[j], sp[j]] = a
        A[sp[j], 0] = b[:, 0]  # the approximant is driven by eta1
        E[j, sp[j]], E[j, 0] = c[0], d[0, 0]
        E[4 + j, sp[j]], E[4 + j, 0], E[4 + j, 1] = (c @ a)[0], (c @ b)[0, 0], d[0, 0]
    A[sv, sv] = pl.A
    A[sv] += pl.B[:, :8] @ E
    B[sv, 1:] = pl.B[:, 8:]
    Cy = pl.D[:, :8] @ E
    Cy[:, sv] += pl.C
    Dy = np.hstack([np.zeros((len(pl.outputs), 1)), pl.D[:, 8:]])
    Cz = np.zeros((len(points), N))
    Dz = np.zeros((len(points), 1 + nu))
    for k, (r, s) in enumerate(zip(acc_rows, sw, strict=True)):
        A[s] += Bwab @ Cy[r : r + 1]
        A[s, s] += Aw
        B[s] += Bwab @ Dy[r : r + 1]
        Cz[k] = Dwab @ Cy[r : r + 1]
        Cz[k, s] += Cwab[0]
        Dz[k] = Dwab @ Dy[r : r + 1]
    DF = np.hstack([np.zeros((nu, 1)), np.diag(rho)])
    pade_states = [f"pade{j + 1}[{i}]" for j, p in enumerate(parts) for i in range(p[0].shape[0])]
    states = (
        "eta1", "eta1_dot", *pade_states, *pl.states,
        *(f"wab_{p}[{i}]" for p in points for i in range(nw)),
    )  # fmt: skip
    C = [Cz, np.zeros((nu, N)), Cy]
    D = [Dz, DF, Dy]
    outputs = (*(f"z_acc_{p}" for p in points), *(f"z_{f}" for f in forces), *pl.outputs)
    inputs = ("w", *forces)
    if sensor_noise is not None:  # noise inputs after w, before the forces
        ny = len(pl.outputs)
        sigma = _weights("sensor_noise", sensor_noise, pl.outputs, "per unit white noise")
        B = np.hstack([B[:, :1], np.zeros((N, ny)), B[:, 1:]])
        D = [np.hstack([d[:, :1], np.zeros((d.shape[0], ny)), d[:, 1:]]) for d in D]
        D[2][:, 1 : 1 + ny] = np.diag(sigma)
        inputs = ("w", *(f"n_{y}" for y in pl.outputs), *forces)
    if not isinstance(full_state, bool | np.bool_):
        raise InputError("full_state", full_state, "must be True or False")
    if full_state:
        C, D = [np.eye(N), *C], [np.zeros((N, len(inputs))), *D]
        outputs = (*states, *outputs)
    return PlantMatrices(
        A, B, np.vstack(C), np.vstack(D), inputs=inputs, outputs=outputs, states=states,
        name=f"railss_design_{model}",
    )  # fmt: skip


def design_plant(
    vehicle: Vehicle | None = None,
    speed_kmh: float = 250.0,
    model: str = "flexible",
    *,
    at=None,
    x=None,
    pade_order: int = 8,
    track="poor",
    actuators_x=(),
    force_weight=1e-4,
    n_bending: int | None = None,
    standard: str = "en12299",
    sensor_noise=None,
    full_state: bool = False,
    actuator=None,
) -> ct.StateSpace:
    """A plant for controller synthesis: track noise, Padé delays, vehicle, Wa·Wb.

    White noise ``w`` of unit intensity drives the shaping filter of eq. (25)
    (the irregularity ``eta1`` under the leading axle), Padé approximants give
    the other axles' inputs (delays ``d_j = (tau_1 - tau_j)``), and the vehicle
    with its actuators (:func:`railss.active.plant.plant`) gives the measured
    signals; Wa·Wb (eqs. 27-28) weights the carbody accelerations.  The
    performance outputs ``z`` make ``E[zᵀz]`` the H2 cost: the weighted
    acceleration variances plus ρ² times the force variances.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speed_kmh : float
        Vehicle speed, km/h.
    model : {'flexible', 'rigid'}
    at : iterable of str, optional
        Named points (``front``, ``centre``, ``rear``) of the weighted and the
        measured signals.
    x : iterable of float, optional
        Positions from the front end, m.  With neither ``at`` nor ``x`` the
        three named points are used.
    pade_order : int
        Order of the Padé approximants of the axle delays, a whole number
        from 1 to 10 (see the error table in ``docs/comfort.rst``).
    track : {'poor', 'good'} or float
        Track quality or the constant A of eq. (23), rad·m.
    actuators_x : iterable of float
        Positions of carbody point actuators, m from the front end.
    force_weight : float or sequence of float
        Weight ρ of each actuator force, (m/s²)/N: ``z_F = ρ F``; finite and > 0.
    n_bending : int, optional
        Flexible carbody modes; the vehicle's carbody by default.
    standard : {'en12299', 'iso2631-4', 'iso2631-1', 'sperling'}
        The weighting of the accelerations (:data:`railss.standards.weighting.STANDARDS`;
        ``iso2631`` is ``iso2631-4``): a Wa·Wb variant, 8 states per point, or
        Sperling's B_z, 3.
    sensor_noise : float or sequence of float, optional
        Add a noise input ``n_<signal>`` to every measured signal, scaled by
        this (one number, or one per measured signal, in its unit per unit
        white noise; each finite and > 0), as H2 synthesis needs (``D21`` of
        full row rank).
    full_state : bool
        Output the states first (``C = I``, ``D = 0``), as
        :func:`control.create_statefbk_iosystem` needs for full-state feedback.
    actuator : None, float, Actuator or LTI system, optional
        Actuator dynamics (:func:`design_plant_matrices`).

    Returns
    -------
    control.StateSpace
        Inputs ``w`` (the disturbance), the noise inputs ``n_<signal>`` if
        ``sensor_noise`` is given, then ``F_sec1, F_sec2, F_x...`` (N);
        outputs ``z_acc_<pt>`` (weighted accelerations, m/s²), ``z_F_sec1,
        z_F_sec2, z_F_x...`` (weighted forces), then the measured signals of
        :func:`railss.active.plant.plant`; states ``eta1, eta1_dot``, ``pade<j>[i]``,
        the vehicle's, ``wab_<pt>[i]`` (with ``full_state``, also the first
        outputs).
    """
    return design_plant_matrices(
        vehicle, speed_kmh, model, at=at, x=x, pade_order=pade_order, track=track,
        actuators_x=actuators_x, force_weight=force_weight, n_bending=n_bending,
        standard=standard, sensor_noise=sensor_noise, full_state=full_state,
        actuator=actuator,
    ).statespace()  # fmt: skip
