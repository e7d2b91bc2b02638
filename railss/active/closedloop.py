r"""A controller wired to the plant by signal names, and the closed loop as arrays.

A controller ``K`` (any continuous-time python-control LTI system) is wired to
the plant of :func:`railss.active.plant.plant_matrices` **by signal names**: its
inputs are measurable signals (``v_pivot1``, ``acc_centre``, ``d_sec2``, ...),
its outputs actuator inputs (``F_sec1``, ``F_sec2``, ``F_x<pos>``); an
actuator that K does not drive gets no force.  With the plant
``x' = A x + B_e e + B_F u``, ``y = C x + D_e e + D_F u`` (``e = [η; η']``,
the four axle inputs and their rates) and ``K = (A_k, B_k, C_k, D_k)``, the
loop ``u = S (C_k x_k + D_k y)`` (``S`` places K's outputs among the
actuators) closes when ``I - S D_k D_F`` is invertible:

.. math::  u = L\,(S C_k x_k + S D_k C x + S D_k D_e e), \qquad
           L = (I - S D_k D_F)^{-1},

and the closed loop ``X' = A_{cl} X + B_{cl} e`` (``X = [x; x_k]``) is LTI in
the four delayed axle inputs: :mod:`railss.active.loopcov` computes its exact
covariances, :mod:`railss.active.loopint` the direct integral on any track.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import control as ct

from ..covariance.spectral import _GAP, _min_gap
from ..errors import InputError
from ..model.prepared import PreparedModel, prepare
from ..model.statespace import point_signal
from ..standards.weighting import check_standard, wab_poles_residues, wab_response
from ..vehicle.argument import as_vehicle
from ..vehicle.carbody import POINT_NAMES
from ..vehicle.params import Vehicle
from .kfreq import ControllerFrequency, controller_frequency
from .plant import PIVOT_SIGNALS, SECONDARY_ACTUATORS, plant_matrices

__all__ = ["ClosedLoop", "closed_loop", "closed_loop_of", "controller_matrices", "loop_response"]

_POINT = re.compile(r"^(w|v|acc)_(.+)$")


def controller_matrices(controller) -> tuple[np.ndarray, ...]:
    """A controller's realization and signal names, checked.

    Parameters
    ----------
    controller : control.StateSpace or control.TransferFunction
        Continuous-time and proper; inputs named after measurable plant
        signals, outputs after actuator inputs, each name once.

    Returns
    -------
    A, B, C, D : ndarray
        A realization (a transfer function is converted once).
    inputs, outputs : tuple of str

    Raises
    ------
    InputError
        Named ``controller`` for something that is not an LTI system, a
        discrete-time or improper one, or a repeated signal name.
    """
    import control as ct

    if not isinstance(controller, ct.StateSpace | ct.TransferFunction):
        rule = "must be a control.StateSpace or TransferFunction"
        raise InputError("controller", type(controller).__name__, rule)
    if controller.isdtime(strict=True):
        rule = f"must be continuous-time (it has dt={controller.dt})"
        raise InputError("controller", controller.name, rule)
    if isinstance(controller, ct.TransferFunction):
        for i in range(controller.noutputs):
            for j in range(controller.ninputs):
                num = np.trim_zeros(np.atleast_1d(controller.num[i][j]), "f")
                den = np.trim_zeros(np.atleast_1d(controller.den[i][j]), "f")
                if len(num) > len(den):
                    rule = "must be proper (numerator degree <= denominator degree)"
                    pair = f"{controller.input_labels[j]} -> {controller.output_labels[i]}"
                    raise InputError("controller", pair, rule)
        ss = _tf_realization(controller)
    else:
        ss = controller
    inputs, outputs = tuple(controller.input_labels), tuple(controller.output_labels)
    for kind, names in (("input", inputs), ("output", outputs)):
        for name in names:
            if names.count(name) > 1:
                raise InputError(f"controller {kind}", name, "must appear once")
    n = ss.nstates
    A = np.asarray(ss.A, dtype=float).reshape(n, n)
    B = np.asarray(ss.B, dtype=float).reshape(n, len(inputs))
    C = np.asarray(ss.C, dtype=float).reshape(len(outputs), n)
    D = np.asarray(ss.D, dtype=float).reshape(len(outputs), len(inputs))
    if not all(np.all(np.isfinite(a)) for a in (A, B, C, D)):
        raise InputError("controller", controller.name, "must have finite matrices")
    return A, B, C, D, inputs, outputs


def _tf_realization(tf) -> ct.StateSpace:
    """A realization of a transfer-function matrix entry by entry (no slycot needed).

    Each entry ``(i, j)`` is realized as a SISO system; the states are
    stacked, entry ``(i, j)`` reading input ``j`` and adding to output ``i``.
    Not minimal, but exact, which is all the covariance needs.
    """
    import control as ct

    if tf.ninputs == 1 and tf.noutputs == 1:
        return ct.ss(tf)
    blocks = [
        (i, j, ct.ss(ct.tf(tf.num[i][j], tf.den[i][j])))
        for i in range(tf.noutputs)
        for j in range(tf.ninputs)
    ]
    n = sum(b.nstates for _, _, b in blocks)
    A, B = np.zeros((n, n)), np.zeros((n, tf.ninputs))
    C, D = np.zeros((tf.noutputs, n)), np.zeros((tf.noutputs, tf.ninputs))
    k = 0
    for i, j, b in blocks:
        sl = slice(k, k + b.nstates)
        A[sl, sl], B[sl, j], C[i, sl] = b.A, b.B[:, 0], b.C[0]
        D[i, j] = b.D[0, 0]
        k += b.nstates
    return ct.ss(A, B, C, D)


def _wiring(vehicle: Vehicle, inputs, outputs) -> tuple[list, list, list]:
    """Points to measure (named, positions) and carbody actuator positions, from the names."""
    at, xs, act = [], [], []
    for name in inputs:
        m = _POINT.match(name)
        if name in PIVOT_SIGNALS:
            continue
        if m is None:
            rule = "must be a measurable signal: w_<pt>, v_<pt>, acc_<pt>, " + ", ".join(
                PIVOT_SIGNALS
            )
            raise InputError("controller input", name, rule)
        suffix = m.group(2)
        if suffix in POINT_NAMES:
            at.append(suffix)
        else:
            xs.append(_position("controller input", name, suffix, vehicle))
    for name in outputs:
        if name in SECONDARY_ACTUATORS:
            continue
        if not name.startswith("F_"):
            rule = "must be an actuator input: F_sec1, F_sec2 or F_x<pos>"
            raise InputError("controller output", name, rule)
        act.append(_position("controller output", name, name[2:], vehicle))
    return sorted(set(at), key=POINT_NAMES.index), sorted(set(xs)), act


def _position(kind: str, name: str, suffix: str, vehicle: Vehicle) -> float:
    """The position of a point signal ``x<pos>`` (the inverse of point_signal)."""
    rule = f"names a point as x<pos> with 0 <= pos <= L = {vehicle.L:g} m (x3p7 for 3.7 m)"
    try:
        value = float(suffix[1:].replace("p", ".").replace("m", "-")) if suffix[:1] == "x" else None
    except ValueError:
        value = None
    if value is None or not 0 <= value <= vehicle.L:
        raise InputError(kind, name, f"must be a plant signal: {rule}")
    canonical = point_signal(f"x={value:g}")
    if canonical != suffix:
        raise InputError(kind, name, f"must be written with {canonical} for {value:g} m")
    return value


@dataclass(frozen=True, eq=False)
class ClosedLoop:
    r"""The vehicle with a controller in the loop, as arrays (speed-independent).

    ``X' = A X + B e`` with ``X = [x; x_k]`` and ``e = [η1..η4, η1'..η4']``;
    the weighted-acceleration channel is ``a = C_acc X + D_acc e`` (carbody
    coordinates, before Wa·Wb) and the actuator channel
    ``z = C_aux X + D_aux e`` (forces, ``d_sec1``, ``d_sec2``, relative
    velocities, :attr:`aux_names`).

    Parameters
    ----------
    vehicle : Vehicle
    model : str
    standard : str
        Weighting variant.
    A, B, C_acc, D_acc, C_aux, D_aux : ndarray
        The closed loop.
    aux_names : tuple of str
    actuators : tuple of str
        Actuators the controller drives, in its output order.
    wiring : tuple
        How the controller is wired (bending modes, actuator positions,
        measured points, K's inputs, its realization and the placement ``S``),
        from which :attr:`response` is built on demand.
    """

    vehicle: Vehicle
    model: str
    standard: str
    A: np.ndarray
    B: np.ndarray
    C_acc: np.ndarray
    D_acc: np.ndarray
    C_aux: np.ndarray
    D_aux: np.ndarray
    aux_names: tuple[str, ...]
    actuators: tuple[str, ...]
    wiring: tuple

    @cached_property
    def response(self) -> tuple:
        """The second-order model, sensor rows, controller and ``S`` of the direct route."""
        nb, act_x, at, xs, k_in, K, S = self.wiring
        return (*_response_rows(self.vehicle, self.model, nb, act_x, at, xs, k_in), K, S)

    @cached_property
    def k_frequency(self) -> ControllerFrequency:
        """``K(iω)`` in bounded memory (:func:`railss.active.kfreq.controller_frequency`)."""
        return controller_frequency(self.wiring[5])

    @property
    def n_carbody(self) -> int:
        """Number of carbody coordinates (z_c, theta_c, T_n...)."""
        return self.C_acc.shape[0]

    @cached_property
    def poles(self) -> np.ndarray:
        """Closed-loop poles (the vehicle's and the controller's, coupled)."""
        return self._eigen[0]

    @cached_property
    def _eigen(self) -> tuple[np.ndarray, np.ndarray]:
        return np.linalg.eig(self.A)

    @cached_property
    def _V_inv(self) -> np.ndarray | None:
        """The inverse of the eigenvector matrix; None where it is singular (defective A)."""
        try:
            return np.linalg.inv(self._eigen[1])
        except np.linalg.LinAlgError:
            return None

    @cached_property
    def _left(self) -> np.ndarray:
        """``V⁻¹ (B_η + A B_η')``: the modal input of each axle, both channels'."""
        return self._V_inv @ (self.B[:, :4] + self.A @ self.B[:, 4:])

    def _residues(self, C: np.ndarray, D: np.ndarray) -> tuple[np.ndarray, ...]:
        """rho[j, v, m] and D0[j, m], D1[j, m] of H_j = D0 + s D1 + Σ rho/(s - λ)."""
        rho = np.einsum("mv,vj->jvm", C @ self._eigen[1], self._left)
        Bd = self.B[:, 4:]
        return rho, (D[:, :4] + C @ Bd).T.copy(), D[:, 4:].T.copy()

    def _H(self, s: np.ndarray, rho, D0, D1) -> np.ndarray:
        s = np.atleast_1d(s)
        lam = self.poles
        return D0 + s[:, None, None] * D1 + np.einsum("sv,jvm->sjm", 1.0 / (s[:, None] - lam), rho)

    @cached_property
    def residue_form_ok(self) -> bool:
        """Whether the partial-fraction form is well conditioned (as in
        railss.covariance.spectral)."""
        (lam, V), V_inv = self._eigen, self._V_inv
        if V_inv is None or _min_gap(lam, wab_poles_residues(self.standard)[0]) <= _GAP:
            return False
        # the Frobenius-norm condition number bounds the 2-norm one from above
        return bool(np.linalg.norm(V) * np.linalg.norm(V_inv) < 1e8 or np.linalg.cond(V) < 1e8)

    @cached_property
    def _weighted(self) -> tuple[np.ndarray, ...]:
        """Fixed poles and the residues of Wa·Wb·H_j; and the H_j pieces."""
        parts = self._residues(self.C_acc, self.D_acc)
        lam = self.poles
        pw, rw = wab_poles_residues(self.standard)
        H_at_w = self._H(pw, *parts)  # (8, 4, nc)
        poles = np.concatenate([lam, pw])
        r = np.concatenate(
            [
                parts[0] * wab_response(lam, self.standard)[None, :, None],
                np.transpose(H_at_w, (1, 0, 2)) * rw[None, :, None],
            ],
            axis=1,
        )
        return poles, r, parts

    @cached_property
    def _unweighted(self) -> tuple[np.ndarray, ...]:
        parts = self._residues(self.C_aux, self.D_aux)
        return self.poles, parts[0], parts


def closed_loop(
    vehicle: Vehicle | None, model: str, controller, *, standard: str = "en12299"
) -> ClosedLoop:
    """Wire a controller to the plant by signal names and close the loop.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    model : {'flexible', 'rigid'}
    controller : control.StateSpace or control.TransferFunction
        Continuous-time, proper; inputs are measurable signals of
        :func:`railss.active.plant.plant` (``w_/v_/acc_<pt>`` at any carbody
        point, ``v_pivot1``, ``d_sec2``, ``acc_bogie1``, ...), outputs
        actuator inputs (``F_sec1``, ``F_sec2``, ``F_x<pos>``; a carbody
        actuator is placed where its name says).
    standard : str
        Weighting variant.

    Returns
    -------
    ClosedLoop

    Raises
    ------
    InputError
        Naming the culprit: a controller that is not continuous-time LTI or
        not proper, a signal the plant does not have, a singular algebraic
        loop ``I - D_K D_F``, or a closed loop that is not asymptotically
        stable (the pole).
    """
    return closed_loop_of(prepare(as_vehicle(vehicle), model), controller, standard=standard)


def closed_loop_of(prepared: PreparedModel, controller, *, standard: str = "en12299") -> ClosedLoop:
    """The closed loop of :func:`closed_loop` on a prepared model, kept on it.

    Parameters
    ----------
    prepared : PreparedModel
        The vehicle and model (:func:`railss.model.prepared.prepare`).
    controller, standard
        As for :func:`closed_loop`.

    Returns
    -------
    ClosedLoop
        The same object for every call with this prepared model, weighting and
        controller realization (kept by :meth:`~railss.model.memo.Derived.derived`).
    """
    standard = check_standard(standard)
    realization = controller_matrices(controller)
    key = ("closed_loop", standard, *realization[4:], *(a.tobytes() for a in realization[:4]))
    key += tuple(a.shape for a in realization[:4])
    return prepared.derived(key, lambda: _close(prepared, standard, *realization))


LOOP_COND_MAX = 1e5
"""Largest condition number of the algebraic loop ``I − D_K D_F`` accepted.

The closed loop's matrices carry ``(I − D_K D_F)⁻¹``; its rounding grows
with the condition number (a loop with ``1 − D_K D_F = 1e-8`` put the
covariance and the direct integral 5e-6 apart), and 1e5 keeps the
closed-loop covariance within the 1e-8 of the direct integral."""

STABILITY_MARGIN = 1e-12
"""A closed-loop pole s is stable when ``Re s < −STABILITY_MARGIN · max(|s|, 1 rad/s)``."""


def _close(prepared, standard, Ak, Bk, Ck, Dk, k_in, k_out) -> ClosedLoop:
    """The closed loop of :func:`closed_loop` for a checked controller realization."""
    vehicle, model, nb = prepared.vehicle, prepared.model, prepared.n_bending
    at, xs, act_x = _wiring(vehicle, k_in, k_out)
    pm = plant_matrices(
        vehicle, model, at=at or None, x=[*xs, *act_x] or None, actuators_x=act_x, n_bending=nb
    )
    n = pm.A.shape[0] // 2
    nc = 2 + nb
    forces = pm.inputs[8:]
    y = pm.select(outputs=k_in)
    S = np.zeros((len(forces), len(k_out)))
    for i, name in enumerate(k_out):
        S[forces.index(name), i] = 1.0
    Cm, Dme, DmF = y.C, y.D[:, :8], y.D[:, 8:]
    Dt = S @ Dk
    loop = np.eye(len(forces)) - Dt @ DmF
    cond = np.linalg.cond(loop)
    Lg = np.linalg.inv(loop) if np.isfinite(cond) and cond <= LOOP_COND_MAX else None
    if Lg is None or np.max(np.abs(loop @ Lg - np.eye(len(forces)))) > 1e-10:
        fed = [k_in[i] for i in np.flatnonzero(np.any(DmF != 0, axis=1))]
        raise InputError(
            "controller", f"feedthrough from {', '.join(fed) or 'its inputs'}",
            f"makes the algebraic loop I - D_K D_F nearly singular (condition number "
            f"{cond:.3g} > {LOOP_COND_MAX:.0e}): the actuator force is not determined to "
            "the accuracy railss guarantees",
        )  # fmt: skip
    Ux, Uk, Ue = Lg @ Dt @ Cm, Lg @ S @ Ck, Lg @ Dt @ Dme
    Be, Bu = pm.B[:, :8], pm.B[:, 8:]
    A = np.block([[pm.A + Bu @ Ux, Bu @ Uk], [Bk @ (Cm + DmF @ Ux), Ak + Bk @ DmF @ Uk]])
    B = np.vstack([Be + Bu @ Ue, Bk @ (Dme + DmF @ Ue)])

    def close(Cz, Dze, DzF):
        return np.hstack([Cz + DzF @ Ux, DzF @ Uk]), Dze + DzF @ Ue

    C_acc, D_acc = close(pm.A[n : n + nc], pm.B[n : n + nc, :8], pm.B[n : n + nc, 8:])
    used = [forces.index(name) for name in k_out]
    dsec = pm.select(outputs=("d_sec1", "d_sec2"))
    rel = []
    for name in k_out:
        if name in SECONDARY_ACTUATORS:
            rel.append(dsec.C[SECONDARY_ACTUATORS.index(name)] @ pm.A)  # d_sec' (no feedthrough)
        else:
            rel.append(pm.select(outputs=["v_" + name[2:]]).C[0])
    Cz = np.vstack([np.zeros((len(k_out), 2 * n)), dsec.C, *rel])
    DzF = np.zeros((Cz.shape[0], len(forces)))
    DzF[np.arange(len(k_out)), used] = 1.0
    C_aux, D_aux = close(Cz, np.zeros((Cz.shape[0], 8)), DzF)
    aux = (*k_out, "d_sec1", "d_sec2", *(f"v_rel_{u}" for u in k_out))
    cl = ClosedLoop(
        vehicle, model, standard, A, B, C_acc, D_acc, C_aux, D_aux, aux, tuple(k_out),
        (nb, act_x, at, xs, k_in, (Ak, Bk, Ck, Dk), S),
    )  # fmt: skip
    worst = cl.poles[np.argmax(cl.poles.real)]
    if not worst.real < -STABILITY_MARGIN * max(abs(worst), 1.0):
        raise InputError(
            "controller",
            f"closed-loop pole {worst.real:.6g}{worst.imag:+.6g}j",
            "must leave the closed loop asymptotically stable: every pole s with "
            f"Re s < -{STABILITY_MARGIN:g}·max(|s|, 1 rad/s) (an integrator's pole at 0 "
            "is not stable)",
        )
    return cl


def _response_rows(vehicle, model, nb, act_x, at, xs, k_in):
    """The second-order model and sensor rows the frequency-domain route needs."""
    from ..vehicle.carbody import carbody_points
    from .plant import actuated_model, sensor_rows

    eom = actuated_model(vehicle, model, n_bending=nb, actuators_x=act_x)
    points = carbody_points(vehicle, at or None, [*xs, *act_x] or None)
    names, Sq, Sv, Sa = sensor_rows(vehicle, eom, points)
    rows = [names.index(k) for k in k_in]
    return eom, Sq[rows], Sv[rows], Sa[rows]


# ------------------------------------------------------------ direct integral
class _LoopResponse:
    """The closed-loop carbody displacements per axle, solved at each frequency."""

    def __init__(self, cl: ClosedLoop) -> None:
        self.cl = cl

    def solve(self, omega: np.ndarray) -> np.ndarray:
        """Coordinates q per unit axle displacement: (K + iωC − ω²M − Bf S K Y) q = (R + iωP)."""
        eom, Sq, Sv, Sa, _, S = self.cl.response
        w = np.atleast_1d(np.asarray(omega, dtype=float))[:, None, None]
        Z = eom.K + 1j * w * eom.C - w**2 * eom.M
        Y = Sq + 1j * w * Sv - w**2 * Sa  # (N, ny, n)
        Z = Z - eom.Bf @ S @ self.cl.k_frequency(w[:, 0, 0]) @ Y
        return np.linalg.solve(Z, eom.R + 1j * w * eom.P)

    @property
    def n_dof(self) -> int:
        """Number of second-order coordinates."""
        return self.cl.response[0].n_dof

    def frequency_response(self, omega: np.ndarray) -> np.ndarray:
        """The carbody rows of :meth:`solve`, shape (len(omega), nc, 4)."""
        return self.solve(omega)[:, : self.cl.n_carbody, :]


def loop_response(cl: ClosedLoop, omega) -> tuple[np.ndarray, np.ndarray]:
    """Carbody-coordinate accelerations and actuator forces per unit axle input, solved directly.

    Parameters
    ----------
    cl : ClosedLoop
    omega : array_like
        Angular frequencies, rad/s.

    Returns
    -------
    acc : ndarray, complex, shape (len(omega), nc, 4)
    force : ndarray, complex, shape (len(omega), len(cl.actuators), 4)
    """
    _, Sq, Sv, Sa, _, _ = cl.response
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    q = _LoopResponse(cl).solve(w)
    Y = Sq + 1j * w[:, None, None] * Sv - w[:, None, None] ** 2 * Sa
    return -(w**2)[:, None, None] * q[:, : cl.n_carbody], cl.k_frequency(w) @ Y @ q
