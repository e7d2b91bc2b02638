r"""An optimal (LQG) controller designed on the Padé design plant, and its design-plant value.

:func:`lqg_design` solves the two Riccati equations of the LQG problem on
:func:`railss.design.pade.design_plant_matrices` (white track noise through the
shaping filter of eq. 25, the axle delays as Padé approximants, the vehicle
with its actuators and sensors, Wa·Wb of eqs. 27-28 on the carbody
accelerations):

* the regulator ``u = -K_x x̂`` minimises ``E[zᵀz]``, the sum of the weighted
  acceleration variances at the chosen points plus ρ² times the force
  variances (:func:`control.lqr` with the cross term ``N = C_zᵀ D_zu``);
* the Kalman filter (:func:`control.lqe`) estimates the state from the
  measured signals, with the track noise ``w`` as process noise and a white
  noise of intensity ``σ²`` on each measurement.

The controller, ``x̂' = (A - B_u K_x - L C_y + L D_yu K_x) x̂ + L y``,
``u = -K_x x̂``, has the design plant's order, and copies of the Wa·Wb poles
(the estimator's error in the weighting states is unobservable);
:func:`balanced_truncation` removes them and the other weak states (about 90
states become about 30 for the same N_MV to four digits).  It is judged exactly by
:func:`railss.comfort` with ``controller=``; :func:`design_comfort` gives the
value the design plant itself predicts (with the Padé error), and
``force_rms_target`` tunes ρ (:mod:`railss.design.target`) so that the exact
r.m.s. force of the busier actuator meets a budget.
"""

from __future__ import annotations

import math
from numbers import Real
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg

if TYPE_CHECKING:
    import control as ct

from ..active.actuator import as_actuator
from ..errors import InputError
from ..realvalue import as_real
from ..ride.comfort_index import n_mv
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle
from .pade import design_plant_matrices
from .target import (
    RHO_MAX,
    RHO_MIN,
    Regulator,
    bounded_search,
    check_weight,
)

__all__ = [
    "DEFAULT_MEASURED",
    "DEFAULT_NOISE",
    "balanced_truncation",
    "design_comfort",
    "lqg_design",
]

DEFAULT_MEASURED = ("v_pivot1", "v_pivot2", "acc_front", "acc_centre", "acc_rear")
"""Measured signals of :func:`lqg_design` by default: pivot velocities and three accelerometers."""

DEFAULT_NOISE = {"w": 1e-4, "v": 1e-3, "acc": 1e-2, "d": 1e-4}
"""Sensor noise σ per unit white noise by kind of signal: displacement (m), velocity (m/s),
acceleration (m/s²), secondary deflection (m)."""


_INPUT_NOISE = 0.0
"""Process noise on each force command, N per unit white noise, with actuator dynamics."""


def _noise(measured: tuple[str, ...], sensor_noise) -> np.ndarray:
    if sensor_noise is None:
        kinds = [s.split("_")[0] if not s.startswith("v_pivot") else "v" for s in measured]
        return np.array([DEFAULT_NOISE["acc" if k == "acc" else k] for k in kinds])
    sigma = np.atleast_1d(np.asarray(sensor_noise, dtype=object)).ravel()
    if sigma.size == 1:
        sigma = np.repeat(sigma, len(measured))
    if sigma.size != len(measured):
        raise InputError(
            "sensor_noise",
            sensor_noise,
            f"must be one number or one per measured signal ({len(measured)})",
        )
    for s in sigma:
        if isinstance(s, bool) or not isinstance(s, Real) or not 0 < as_real(s) < math.inf:
            raise InputError("sensor_noise", s, "must be a finite number > 0")
    return sigma.astype(float)


def _plant(vehicle, speed_kmh, model, at, x, actuators_x, pade_order, track, n_bending, rho):
    return design_plant_matrices(
        vehicle, speed_kmh, model, at=at, x=x, pade_order=pade_order, track=track,
        actuators_x=actuators_x, force_weight=rho, n_bending=n_bending,
    )  # fmt: skip


def _split(P, measured):
    z = [i for i, s in enumerate(P.outputs) if s.startswith("z_")]
    for s in measured:
        if s not in P.outputs[len(z) :]:
            raise InputError(
                "measured",
                s,
                f"must be a measured signal of the design plant: {', '.join(P.outputs[len(z) :])}",
            )
    y = [P.outputs.index(s) for s in measured]
    return z, y


def _regulator(P, z) -> np.ndarray:
    import control as ct

    Cz, Dz = P.C[z], P.D[z][:, 1:]
    # scipy's Riccati solver whether or not slycot is installed: the same gains everywhere
    K, _, _ = ct.lqr(P.A, P.B[:, 1:], Cz.T @ Cz, Dz.T @ Dz, Cz.T @ Dz, method="scipy")
    return np.asarray(K)


def _estimator(P, y, sigma, input_noise: float = 0.0) -> np.ndarray:
    import control as ct

    # with actuator dynamics a small process noise on the commands (N per unit white
    # noise) lets the filter move the actuator states' poles too: without it they stay
    # where the actuator's own are, twice in the closed loop, nearly defective
    G = P.B if input_noise else P.B[:, :1]
    Qn = np.diag([1.0, *([input_noise**2] * (G.shape[1] - 1))])
    L, _, _ = ct.lqe(P.A, G, P.C[y], Qn, np.diag(sigma**2), method="scipy")
    return np.asarray(L)


def _factor(W: np.ndarray) -> np.ndarray:
    """F with F Fᵀ = W for a symmetric positive semidefinite W (negative rounding clipped)."""
    w, V = np.linalg.eigh(0.5 * (W + W.T))
    return V * np.sqrt(np.clip(w, 0.0, None))


def _truncate(A, B, C, hsv_tol, order=None):
    """Square-root balanced truncation of a stable (A, B, C)."""
    Lc = _factor(scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T))
    Lo = _factor(scipy.linalg.solve_continuous_lyapunov(A.T, -C.T @ C))
    U, hsv, Vt = np.linalg.svd(Lo.T @ Lc)
    if hsv[0] == 0:
        return A[:0, :0], B[:0], C[:, :0]
    r = int(np.sum(hsv > max(hsv_tol, 1e-14) * hsv[0]))
    if order is not None:  # a fixed order (the ρ search: the force then varies smoothly)
        r = int(min(order, np.sum(hsv > 1e-14 * hsv[0])))
    S = np.diag(hsv[:r] ** -0.5)
    T, Ti = Lc @ Vt[:r].T @ S, S @ U[:, :r].T @ Lo.T
    return Ti @ A @ T, Ti @ B, C @ T


def balanced_truncation(
    controller: ct.StateSpace, *, hsv_tol: float = 1e-5, order: int | None = None
) -> ct.StateSpace:
    """A controller with its weak states removed (square-root balanced truncation).

    The controller is split into its stable and unstable parts (an ordered
    Schur form, decoupled by a Sylvester equation); the unstable part is kept
    whole.  With the Gramians of the stable part, ``A Wc + Wc Aᵀ + B Bᵀ = 0``,
    ``Aᵀ Wo + Wo A + Cᵀ C = 0``, and its Hankel singular values σ_i, the
    states with ``σ_i <= hsv_tol σ_1`` are dropped; the error is bounded by
    ``‖K - K_r‖_∞ <= 2 Σ_{dropped} σ_i``.

    Parameters
    ----------
    controller : control.StateSpace
        Continuous time, with no pole on the imaginary axis.
    hsv_tol : float
        Relative threshold of the Hankel singular values, 0 <= hsv_tol < 1
        (0 keeps the minimal part).
    order : int, optional
        Keep this many stable states instead (at most the minimal part's).

    Returns
    -------
    control.StateSpace
        Same signal names and D; states ``xr[i]``.

    Raises
    ------
    InputError
        For a bad ``hsv_tol`` or a pole on the imaginary axis.
    """
    import control as ct

    if isinstance(hsv_tol, bool) or not isinstance(hsv_tol, Real) or not 0 <= hsv_tol < 1:
        raise InputError("hsv_tol", hsv_tol, "must be a number from 0 to 1")
    A, B, C, D = (np.asarray(getattr(controller, k), dtype=float) for k in "ABCD")
    if A.shape[0] == 0:
        return controller
    lam = np.linalg.eigvals(A)
    if np.any(np.abs(lam.real) <= 1e-12 * np.maximum(np.abs(lam), 1.0)):
        raise InputError("controller", controller.name, "has a pole on the imaginary axis")
    T, Z, k = scipy.linalg.schur(A, output="real", sort="lhp")  # stable block first
    X = scipy.linalg.solve_sylvester(T[:k, :k], -T[k:, k:], -T[:k, k:])
    Bt = Z.T @ B
    Bt[:k] -= X @ Bt[k:]
    Ct = C @ Z
    Ct[:, k:] += Ct[:, :k] @ X
    As, Bs, Cs = _truncate(T[:k, :k], Bt[:k], Ct[:, :k], hsv_tol, order)
    r = As.shape[0]
    Ar = scipy.linalg.block_diag(As, T[k:, k:])
    Br, Cr = np.vstack([Bs, Bt[k:]]), np.hstack([Cs, Ct[:, k:]])
    return ct.ss(
        Ar, Br, Cr, D, inputs=controller.input_labels, outputs=controller.output_labels,
        states=[f"xr[{i}]" for i in range(r + A.shape[0] - k)], name=controller.name, dt=0,
    )  # fmt: skip


def _controller(P, y, K, L, measured, hsv_tol, order=None):
    import control as ct

    Bu, Cy, Dyu = P.B[:, 1:], P.C[y], P.D[y][:, 1:]
    Ak = P.A - Bu @ K - L @ Cy + L @ Dyu @ K
    full = ct.ss(
        Ak, L, -K, np.zeros((K.shape[0], len(y))), inputs=list(measured),
        outputs=list(P.inputs[1:]), states=[f"xhat_{s}" for s in P.states], name="lqg", dt=0,
    )  # fmt: skip
    return full if hsv_tol is None else balanced_truncation(full, hsv_tol=hsv_tol, order=order)


def lqg_design(
    vehicle: Vehicle | None = None,
    speed_kmh: float = 250.0,
    *,
    model: str = "flexible",
    force_weight: float | None = None,
    force_rms_target: float | None = None,
    measured=DEFAULT_MEASURED,
    sensor_noise=None,
    at=("front", "centre", "rear"),
    x=None,
    actuators_x=(),
    pade_order: int = 8,
    track="poor",
    n_bending: int = 2,
    hsv_tol: float | None = 1e-5,
    actuator=None,
    rho0: float | None = None,
) -> ct.StateSpace:
    """An LQG controller of the active suspension, designed on the Padé design plant.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speed_kmh : float
        The design speed, km/h.
    model : {'flexible', 'rigid'}
    force_weight : float, optional
        ρ of the force terms ``z_F = ρ F``, (m/s²)/N.  Give this or
        ``force_rms_target``.
    force_rms_target : float, optional
        The r.m.s. force budget per actuator, N: ρ is found by a safeguarded
        secant on log ρ (:func:`railss.design.target.solve_force_target`, the
        regulator warm-started by Newton-Kleinman) so that the larger exact
        r.m.s. force among the actuators (:func:`railss.comfort` with
        ``controller=``, at ``speed_kmh`` on ``track``) is within 1 % below it.
    measured : sequence of str
        The measured signals, names of :func:`railss.active.plant.plant`, at the
        points ``at`` and ``x``.
    sensor_noise : float or sequence of float, optional
        Measurement noise σ per unit white noise, one number or one per
        measured signal; by default :data:`DEFAULT_NOISE` by kind.
    at : iterable of str
        Named points whose weighted acceleration is penalised.
    x : iterable of float, optional
        More penalised points, m from the front end; by default the two ends
        of the carbody (0 and L), where N_MV is largest.
    actuators_x : iterable of float
        Positions of carbody point actuators, m from the front end.
    pade_order : int
        Order of the Padé approximants of the axle delays, 1 to 10.
    track : {'poor', 'good'} or float
        The design track (and the track of the force budget).
    n_bending : int
        Bending modes of the flexible carbody.
    hsv_tol : float or None
        Reduce the controller by :func:`balanced_truncation` with this
        threshold; ``None`` keeps the full order.
    actuator : None, float, Actuator or LTI system, optional
        Actuator dynamics (:mod:`railss.active.actuator`): designed for (the
        design plant's force inputs become commands) and judged with (the
        force budget is that of the actual forces).  The controller outputs
        the commands.
    rho0 : float, optional
        First guess of ρ for ``force_rms_target`` (a warm start, such as the
        ρ of a neighbouring design speed).

    Returns
    -------
    control.StateSpace
        Inputs ``measured``, outputs ``F_sec1, F_sec2, F_x...`` (N); states
        ``xr[i]`` (reduced) or ``xhat_<state of the design plant>`` (with
        ``hsv_tol=None``); continuous time.

    Raises
    ------
    InputError
        For both or neither of ``force_weight`` and ``force_rms_target``, a
        value that is not a finite number > 0, or a measured signal the design
        plant does not have.
    """
    vehicle = as_vehicle(vehicle)
    if (force_weight is None) == (force_rms_target is None):
        raise InputError(
            "force_weight", force_weight, "give exactly one of force_weight and force_rms_target"
        )
    target = force_rms_target
    if target is not None and (
        isinstance(target, bool) or not isinstance(target, Real) or not 0 < target < math.inf
    ):
        raise InputError("force_rms_target", target, "must be a finite number > 0, N")
    w = force_weight
    if w is not None and (isinstance(w, bool) or not isinstance(w, Real) or not 0 < w < math.inf):
        raise InputError("force_weight", w, "must be a finite number > 0, (m/s²)/N")
    K, _, _ = _design(
        vehicle, speed_kmh, model, force_weight, target, measured, sensor_noise, at, x,
        actuators_x, pade_order, track, n_bending, hsv_tol, as_actuator(actuator), rho0,
    )  # fmt: skip
    return K


def _design(
    vehicle, speed_kmh, model, force_weight, target, measured, sensor_noise, at, x,
    actuators_x, pade_order, track, n_bending, hsv_tol, actuator, rho0=None,
):  # fmt: skip
    """One LQG design: (controller, log ρ, designs made); the estimator once, ρ by a secant."""
    if x is None:
        x = (0.0, vehicle.L)
    measured = tuple([measured] if isinstance(measured, str) else measured)
    sigma = _noise(measured, sensor_noise)
    P = design_plant_matrices(
        vehicle, speed_kmh, model, at=at, x=x, pade_order=pade_order, track=track,
        actuators_x=actuators_x, force_weight=1.0, n_bending=n_bending, actuator=actuator,
    )  # fmt: skip
    z, y = _split(P, measured)
    L = _estimator(P, y, sigma, 0.0 if actuator is None else _INPUT_NOISE)  # independent of rho
    acc = [i for i in z if P.outputs[i].startswith("z_acc_")]
    reg = Regulator(P.A, P.B[:, 1:], P.C[acc], P.D[acc][:, 1:])
    if target is None:
        check_weight(force_weight)
        try:
            gain = reg.gain(force_weight)
        except (np.linalg.LinAlgError, ValueError):
            raise InputError(
                "force_weight", force_weight, "leaves the regulator's Riccati equation unsolvable"
            ) from None
        K = _controller(P, y, gain, L, measured, hsv_tol)
        return K, math.log(force_weight), 1
    lims = (math.log(RHO_MIN), math.log(RHO_MAX))

    def design(log_rho, tol=None, order=None):
        try:  # the search stays within [RHO_MIN, RHO_MAX]
            gain = reg.gain(math.exp(min(max(log_rho, lims[0]), lims[1])))
        except (np.linalg.LinAlgError, ValueError):
            return None, math.inf
        K = _controller(P, y, gain, L, measured, tol, order)
        try:
            return K, _force_rms(K, vehicle, speed_kmh, model, track, actuator).max()
        except InputError as exc:  # unstable with the exact delays: too little force weight
            if exc.name != "controller":
                raise
            return K, math.inf

    # Table 1 at 250 km/h: about 1.5 kN at rho = 1e-4, the force roughly as rho^-0.8
    rho = 1e-4 * (1500.0 / target) ** 1.25 if rho0 is None else rho0
    # the reduced controller at the first design's order throughout the search
    order = []

    def reduced(log_rho):
        K, f = design(log_rho, hsv_tol, *order[:1])
        order.append(K.nstates)
        return K, f

    # the force the design plant predicts for the full controller, from the
    # innovations form of the filter: x̂' = (A - B K) x̂ + L ν, ν of intensity diag(σ²)
    LVL = (L * sigma**2) @ L.T

    def proxy(log_rho):
        Kx = reg.gain(math.exp(log_rho))
        X = scipy.linalg.solve_continuous_lyapunov(P.A - P.B[:, 1:] @ Kx, -LVL)
        return float(np.sqrt(np.max(np.einsum("ij,jk,ik->i", Kx, X, Kx))))

    exact = reduced if hsv_tol is not None else design
    return bounded_search(exact, proxy, target, rho, use_proxy=actuator is not None)


def _force_rms(K, vehicle, speed_kmh, model, track, actuator=None) -> np.ndarray:
    from ..ride.comfort_index import comfort

    result = comfort(vehicle, speed_kmh, models=model, track=track, controller=K, actuator=actuator)
    return np.array([row.force_rms_N for row in result.actuators])


def design_comfort(
    controller: ct.StateSpace,
    vehicle: Vehicle | None = None,
    speed_kmh: float = 250.0,
    *,
    model: str = "flexible",
    at=("front", "centre", "rear"),
    x=None,
    actuators_x=(),
    pade_order: int = 8,
    track="poor",
    n_bending: int = 2,
) -> tuple[np.ndarray, np.ndarray]:
    """N_MV and r.m.s. forces of a closed loop as the Padé design plant predicts them.

    The controller closes the loop on :func:`railss.design.pade.design_plant_matrices`
    and one Lyapunov solve gives the variances; the difference from
    :func:`railss.comfort` with ``controller=`` is the Padé error.

    Parameters
    ----------
    controller : control.StateSpace
        Inputs among the design plant's measured signals, outputs among its
        forces (continuous time).
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speed_kmh : float
        Vehicle speed, km/h.
    model : {'flexible', 'rigid'}
    at : iterable of str
        Named points.
    x : iterable of float, optional
        Positions from the front end, m.
    actuators_x : iterable of float
        Positions of carbody point actuators, m from the front end.
    pade_order : int
        Order of the Padé approximants, 1 to 10.
    track : {'poor', 'good'} or float
        Track quality or the constant A of eq. (23), rad·m.
    n_bending : int
        Bending modes of the flexible carbody.

    Returns
    -------
    N_MV : ndarray
        Per point (``at``, then ``x``), eq. (29).
    force_rms : ndarray
        Per force of the design plant (``F_sec1, F_sec2, F_x...``), N.

    Raises
    ------
    InputError
        If the closed loop is unstable or the controller has a signal the
        design plant lacks.
    """
    vehicle = as_vehicle(vehicle)
    P = design_plant_matrices(
        vehicle, speed_kmh, model, at=at, x=x, pade_order=pade_order, track=track,
        actuators_x=actuators_x, force_weight=1.0, n_bending=n_bending,
    )  # fmt: skip
    forces = P.inputs[1:]
    nz = sum(1 for s in P.outputs if s.startswith("z_acc_"))
    y = [P.outputs.index(s) for s in controller.input_labels if s in P.outputs]
    if len(y) != controller.ninputs:
        missing = [s for s in controller.input_labels if s not in P.outputs]
        raise InputError("controller input", missing[0], "is not a measured signal of the plant")
    missing = [s for s in controller.output_labels if s not in forces]
    if missing:
        raise InputError("controller output", missing[0], "is not a force of the plant")
    S = np.zeros((len(forces), controller.noutputs))
    S[[forces.index(s) for s in controller.output_labels], range(controller.noutputs)] = 1.0
    Ak, Bk = np.asarray(controller.A), np.asarray(controller.B)
    Ck, Dk = S @ np.asarray(controller.C), S @ np.asarray(controller.D)
    n, nk = P.A.shape[0], Ak.shape[0]
    Cy, Dyw, Dyu = P.C[y], P.D[y][:, :1], P.D[y][:, 1:]
    M = np.linalg.inv(np.eye(len(forces)) - Dk @ Dyu)  # u = M (Ck xk + Dk (Cy x + Dyw w))
    Fz = M @ np.hstack([Dk @ Cy, Ck])
    Fw = M @ Dk @ Dyw
    Bu = P.B[:, 1:]
    Acl = np.block([[P.A, np.zeros((n, nk))], [Bk @ Cy, Ak]])
    Acl[:n] += Bu @ Fz
    Acl[n:] += Bk @ Dyu @ Fz
    Bcl = np.vstack([P.B[:, :1] + Bu @ Fw, Bk @ (Dyw + Dyu @ Fw)])
    if np.max(np.linalg.eigvals(Acl).real) >= 0:
        raise InputError("controller", controller.name, "gives an unstable closed loop")
    if np.any(Fw) or np.any(P.D[:nz, :1]):  # pragma: no cover - w has no feedthrough
        raise InputError("controller", controller.name, "gives a feedthrough from the white noise")
    X = scipy.linalg.solve_continuous_lyapunov(Acl, -Bcl @ Bcl.T)
    Cz = np.hstack([P.C[:nz], np.zeros((nz, nk))]) + P.D[:nz, 1:] @ Fz
    var_acc = np.einsum("ij,jk,ik->i", Cz, X, Cz)
    var_u = np.einsum("ij,jk,ik->i", Fz, X, Fz)
    return n_mv(var_acc), np.sqrt(var_u)
