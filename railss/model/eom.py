r"""Equations of motion of the vehicle (eqs. 7-22), by two independent routes.

Both routes give second-order systems

.. math::  \mathbf M \ddot{\mathbf q} + \mathbf C \dot{\mathbf q} + \mathbf K \mathbf q
           = \mathbf R \boldsymbol\eta + \mathbf P \dot{\boldsymbol\eta}
             + \mathbf B_f \mathbf u

held in an :class:`EquationsOfMotion` object.  ``u`` are actuator forces, N,
which :mod:`railss.active.plant` adds (the models here are passive: ``Bf`` has no
columns).

* :func:`physical_model` assembles the model in physical coordinates from the
  energy expressions (potential energy, kinetic energy, dissipation function)
  of the suspension elements: 10 degrees of freedom with the flexible carbody
  (two bending modes), 8 with the rigid one, any number of bending modes or
  the modes of modal data in general (the vehicle's ``carbody``).
* :func:`symmetric_model` and :func:`antisymmetric_model` write out the
  paper's printed matrices of eqs. (21)-(22), with the misprints corrected
  (see ``docs/model.rst``).  :func:`pm_transform` maps one route onto the
  other (eqs. 15-18); the tests check that they agree to rounding.  The
  printed systems exist only for the paper's beam with two bending modes.

Conventions
-----------
* Bogie 1 is the leading (front) bogie; it carries axles 1 (leading) and 2.
* The carbody pitch ``theta_c`` and the bogie pitch ``theta_b`` are positive
  nose-up; the leading axle of a bogie is at ``z_b + a_b theta_b`` (eq. 14).
* The bogie longitudinal displacement ``x_b`` is positive *rearward*, as in
  the printed matrices.
* Carbody positions are public as ``x``, measured from the **front** end.
  Internally the beam coordinate is ``xi = L - x`` from the rear end (eq. 1),
  and ``s = L/2 - x`` is the distance ahead of the carbody centre, so that the
  carbody deflection is ``w = z_c + s theta_c + sum_n X_n(xi) T_n``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..errors import InputError
from ..vehicle.beam import beam_modes
from ..vehicle.carbody import POINT_NAMES, carbody_points, carbody_shape
from ..vehicle.modaldata import BeamCarbody
from ..vehicle.params import Vehicle
from .assembly import Units, geometry_units, suspension_values

__all__ = [
    "MODELS",
    "N_BENDING",
    "POINT_NAMES",
    "EquationsOfMotion",
    "antisymmetric_model",
    "carbody_points",
    "carbody_shape",
    "check_model",
    "model_bending",
    "physical_model",
    "pm_transform",
    "resolve_models",
    "symmetric_model",
    "unit_model",
]

MODELS = ("rigid", "flexible")
N_BENDING = 2
"""Bending modes of the flexible carbody unless a call asks for others (the paper's two)."""
AXLES = ("eta1", "eta2", "eta3", "eta4")

Model = Literal["rigid", "flexible"]


@dataclass(frozen=True, eq=False)
class EquationsOfMotion:
    """A linear second-order model M q'' + C q' + K q = R eta + P eta' + Bf u.

    Parameters
    ----------
    M, C, K : ndarray, shape (n, n)
        Mass, damping and stiffness matrices.
    R, P : ndarray, shape (n, m)
        Input matrices for the track displacements and velocities.
    coordinates : tuple of str
        Names of the n generalized coordinates.
    inputs : tuple of str
        Names of the m track inputs.
    Bf : ndarray, shape (n, f)
        Input matrix of the actuator forces ``u`` (N); no columns by default.
    force_names : tuple of str
        Names of the f actuator forces.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    R: np.ndarray
    P: np.ndarray
    coordinates: tuple[str, ...]
    inputs: tuple[str, ...]
    Bf: np.ndarray | None = None
    force_names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.Bf is None:
            object.__setattr__(self, "Bf", np.zeros((np.shape(self.M)[0], 0)))
        for name in ("M", "C", "K", "R", "P", "Bf"):
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        object.__setattr__(self, "force_names", tuple(self.force_names))
        if self.Bf.shape != (self.M.shape[0], len(self.force_names)):
            raise ValueError(
                f"Bf has shape {self.Bf.shape}: must be (n_dof, len(force_names)) = "
                f"({self.M.shape[0]}, {len(self.force_names)})"
            )

    @property
    def n_dof(self) -> int:
        """Number of degrees of freedom."""
        return self.M.shape[0]

    def dynamic_stiffness(self, omega: float) -> np.ndarray:
        """K + i omega C - omega² M at one angular frequency (rad/s).

        Parameters
        ----------
        omega : float
            Angular frequency, rad/s.

        Returns
        -------
        ndarray, complex, shape (n, n)
        """
        return self.K + 1j * omega * self.C - omega**2 * self.M

    def frequency_response(self, omega: np.ndarray) -> np.ndarray:
        """Coordinates per unit track input, solved directly at each frequency.

        Solves ``(K + i ω C − ω² M) q = (R + i ω P) η`` for every column of
        the inputs.  This is the reference against which the state-space
        realizations are tested.

        Parameters
        ----------
        omega : array_like
            Angular frequencies, rad/s.

        Returns
        -------
        ndarray, complex, shape (len(omega), n, m)
        """
        w = np.atleast_1d(np.asarray(omega, dtype=float))[:, None, None]
        Z = self.K + 1j * w * self.C - w**2 * self.M
        F = self.R + 1j * w * self.P
        return np.linalg.solve(Z, F)

    def force_response(self, omega: np.ndarray) -> np.ndarray:
        """Coordinates per unit actuator force, solved directly at each frequency.

        Solves ``(K + i ω C − ω² M) q = Bf u`` for every actuator force.

        Parameters
        ----------
        omega : array_like
            Angular frequencies, rad/s.

        Returns
        -------
        ndarray, complex, shape (len(omega), n, f)
        """
        w = np.atleast_1d(np.asarray(omega, dtype=float))[:, None, None]
        Z = self.K + 1j * w * self.C - w**2 * self.M
        return np.linalg.solve(Z, np.broadcast_to(self.Bf, Z.shape[:1] + self.Bf.shape))


def check_model(model: str) -> str:
    """Validate a carbody model name ('rigid' or 'flexible').

    Parameters
    ----------
    model : str

    Returns
    -------
    str
        ``model`` itself.

    Raises
    ------
    InputError
        For any other name.
    """
    if not isinstance(model, str) or model not in MODELS:
        raise InputError("model", model, f"must be one of {', '.join(MODELS)}")
    return model


def resolve_models(models, default: tuple[str, ...] = ("flexible",)) -> tuple[str, ...]:
    """The carbody models a call asks for, validated, in the order given.

    Parameters
    ----------
    models : str, iterable of str or None
        ``"rigid"``, ``"flexible"``, a list of them, or ``"both"``, which means
        ``("flexible", "rigid")``.  ``None`` means ``default``.
    default : tuple of str
        The models when ``models`` is ``None``.

    Returns
    -------
    tuple of str

    Raises
    ------
    InputError
        For an unknown model name or an empty list.
    """
    if models is None:
        models = default
    elif isinstance(models, str):
        models = MODELS[::-1] if models == "both" else (models,)
    try:
        out = tuple(check_model(m) for m in models)
    except TypeError:  # not iterable
        raise InputError("models", models, "must be a model name or a list of them") from None
    if not out:
        raise InputError("models", [], "must hold at least one model")
    return out


def model_bending(model: str, vehicle: Vehicle | None = None, n_bending: int | None = None) -> int:
    """Number of flexible carbody modes of a model: 0 if rigid, else the vehicle's.

    This is the one place that decides it: the vehicle's ``carbody``
    (:class:`railss.vehicle.modaldata.BeamCarbody` with its ``n_bending``, 2 in the
    paper, or the modes of a modal file) unless ``n_bending`` asks for the
    first few of them.

    Parameters
    ----------
    model : {'rigid', 'flexible'}
    vehicle : Vehicle, optional
        Whose carbody counts; without one, the paper's beam (:data:`N_BENDING`).
    n_bending : int, optional
        Flexible modes to keep, 0 to 12 for the beam, at most the modes given
        for modal data; ``None`` keeps all the carbody's.

    Returns
    -------
    int

    Raises
    ------
    InputError
        For an unknown model or a bending count that is not a whole number in range.
    """
    check_model(model)
    if vehicle is not None and not isinstance(vehicle, Vehicle):
        raise InputError("vehicle", vehicle, "must be a railss.Vehicle")
    n = (BeamCarbody(N_BENDING) if vehicle is None else vehicle.carbody).count(n_bending)
    return 0 if model == "rigid" else n


def carbody_coordinates(n_bending: int) -> tuple[str, ...]:
    """Names of the carbody coordinates: z_c, theta_c, T_2, T_3, ..."""
    return ("z_c", "theta_c", *(f"T_{n}" for n in range(2, 2 + n_bending)))


BOGIE_COORDINATES = ("z_b1", "theta_b1", "x_b1", "z_b2", "theta_b2", "x_b2")


# ---------------------------------------------------------------- physical route
def physical_model(
    vehicle: Vehicle, model: Model = "flexible", *, n_bending: int | None = None
) -> EquationsOfMotion:
    """Assemble the model in physical coordinates from its energy expressions.

    Each spring element of stiffness ``2k`` (as in eqs. 8-14) with relative
    displacement ``g·q - h·eta`` adds ``k (g·q - h·eta)²`` to the potential
    energy, hence ``2k gᵀg`` to K and ``2k gᵀh`` to R; dampers likewise add to
    C and P.  The carbody's flexible modes add ``k_mn``, ``c_mn`` and
    ``m_mn`` on their own coordinates (eq. 5 for the beam; ``m omega²`` and
    ``2 zeta m omega`` for modal data), and act on the suspension through
    their shapes and slopes at the pivots (:func:`carbody_shape`).  The
    matrices are sums of the geometry's unit matrices weighted by the
    suspension parameters (:mod:`railss.model.assembly`, cached per geometry).

    Coordinates: ``z_c, theta_c, T_2..T_{n+1}, z_b1, theta_b1, x_b1, z_b2,
    theta_b2, x_b2``; inputs ``eta1..eta4``; no actuator forces
    (:func:`railss.active.plant.actuated_model` adds them).

    Parameters
    ----------
    vehicle : Vehicle
    model : {'flexible', 'rigid'}
        The rigid carbody drops the bending coordinates (8 DOF).
    n_bending : int, optional
        Flexible modes kept (see :func:`model_bending`); all of the
        vehicle's carbody by default (the paper's beam: 2).

    Returns
    -------
    EquationsOfMotion
    """
    nb = model_bending(model, vehicle, n_bending)
    k, c, m = suspension_values([vehicle], nb)
    return unit_model(geometry_units(vehicle, nb), k[0], c[0], m[0])


def unit_model(units: Units, k: np.ndarray, c: np.ndarray, m: np.ndarray) -> EquationsOfMotion:
    """The physical model of one vehicle from its geometry's unit matrices.

    Parameters
    ----------
    units : Units
        :func:`railss.model.assembly.geometry_units` of the vehicle and model.
    k, c : ndarray, shape (4 + nb,)
        Coefficients of the unit matrices (:func:`railss.model.assembly.suspension_values`).
    m : ndarray, shape (8 + nb,)
        Diagonal of the mass matrix.

    Returns
    -------
    EquationsOfMotion
        As :func:`physical_model` gives it.
    """
    U = units.U.reshape(len(units.U), -1)
    n = units.n_dof
    K, C = (np.matmul(x, U).reshape(n, n) for x in (k, c))
    names = (*carbody_coordinates(units.n_bending), *BOGIE_COORDINATES)
    return EquationsOfMotion(np.diag(m), C, K, k[3] * units.U_R, c[3] * units.U_R, names, AXLES)


# ------------------------------------------------------------ printed (±) route
def _pm_parts(v: Vehicle, sign: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Corrected printed M±, C±, K± of eqs. (21)-(22) for the flexible carbody."""
    modes = beam_modes(v.L, 2)
    l1 = np.array([v.L / 2 + v.a_c])  # front pivot, from the rear end (eq. 19)
    X = modes.shape(l1)[:, 0]
    dX = modes.shape(l1, 1)[:, 0]
    m_m, k_m, c_m = v.modal_mass(2), v.modal_stiffness(2), v.modal_damping(2)

    def block(kz: float, kx: float, kth: float, kb: float, km: float, eps: float, lam: float):
        A2 = 2 * (kx * v.h_c * v.h_b - kth)  # K_2 / C_2
        A3 = 4 * kb * v.a_b**2 + 2 * kx * v.h_b**2 + 2 * kth  # K_3 / C_3
        rot = kx * v.h_c**2 + kth
        A_mode = km + 4 * kz * eps**2 + 4 * rot * lam**2  # K_1 / C_1, K_6 / C_6
        if sign > 0:
            return np.array(
                [
                    [4 * kz, 4 * kz * eps, -4 * kz, 0, 0],
                    [4 * kz * eps, A_mode, -4 * kz * eps, 2 * A2 * lam, 4 * kx * v.h_c * lam],
                    [-2 * kz, -2 * kz * eps, 2 * kz + 4 * kb, 0, 0],  # printed: 2k_zc
                    [0, A2 * lam, 0, A3, 2 * kx * v.h_b],
                    [0, 2 * kx * v.h_c * lam, 0, 2 * kx * v.h_b, 2 * kx],
                ]
            )
        A4 = 4 * (kz * v.a_c**2 + rot)
        A5 = 4 * (kz * v.a_c * eps + rot * lam)
        return np.array(
            [
                [A4, A5, -4 * kz * v.a_c, 2 * A2, 4 * kx * v.h_c],  # printed: -4k_zc
                [A5, A_mode, -4 * kz * eps, 2 * A2 * lam, 4 * kx * v.h_c * lam],
                [-2 * kz * v.a_c, -2 * kz * eps, 2 * kz + 4 * kb, 0, 0],  # printed: 2k_zc
                [A2, A2 * lam, 0, A3, 2 * kx * v.h_b],
                [2 * kx * v.h_c, 2 * kx * v.h_c * lam, 0, 2 * kx * v.h_b, 2 * kx],
            ]
        )

    j = 0 if sign > 0 else 1
    K = block(v.k_zc, v.k_xc, v.k_thc, v.k_zb, k_m[j], X[j], dX[j])
    C = block(v.c_zc, v.c_xc, v.c_thc, v.c_zb, c_m[j], X[j], dX[j])
    M = np.diag([v.m_c if sign > 0 else v.J_c, m_m[j], v.m_b, v.J_b, v.m_b])
    return M, C, K


def _pm_model(vehicle: Vehicle, model: Model, sign: int) -> EquationsOfMotion:
    check_model(model)
    carbody = vehicle.carbody
    beam = isinstance(carbody, BeamCarbody)
    if not beam or (model == "flexible" and carbody.n_bending != 2):
        raise InputError(
            "vehicle",
            f"{carbody.n_bending} bending modes" if beam else f"carbody from {carbody.name}",
            "the printed ± systems of eqs. (21)-(22) hold only for the paper's beam with two "
            "bending modes: use railss.model.eom.physical_model (and pm_transform to split it)",
        )
    M, C, K = _pm_parts(vehicle, sign)
    # P and R of eqs. (21)-(22); printed row 4 lacks the moment arm a_b
    R = np.zeros((5, 2))
    P = np.zeros((5, 2))
    R[2, 0], R[3, 1] = 4 * vehicle.k_zb, 4 * vehicle.k_zb * vehicle.a_b
    P[2, 0], P[3, 1] = 4 * vehicle.c_zb, 4 * vehicle.c_zb * vehicle.a_b
    tag = "plus" if sign > 0 else "minus"
    coords = tuple(f"p{i}_{tag}" for i in range(1, 6))
    inputs = (f"eta1_{tag}", f"eta2_{tag}")
    if model == "rigid":
        keep = [0, 2, 3, 4]
        M, C, K = (a[np.ix_(keep, keep)] for a in (M, C, K))
        R, P = R[keep], P[keep]
        coords = tuple(coords[i] for i in keep)
    return EquationsOfMotion(M, C, K, R, P, coords, inputs)


def symmetric_model(vehicle: Vehicle, model: Model = "flexible") -> EquationsOfMotion:
    """The symmetric system of eq. (21), printed matrices with misprints corrected.

    Coordinates p+ of eq. (15): ``z_c, T_2, (z_b1+z_b2)/2, (theta_b1-theta_b2)/2,
    (x_b1-x_b2)/2`` (``T_2`` dropped for the rigid carbody).  Inputs are the
    symmetric excitation modes eta1+, eta2+ of eq. (17).  Rows are the paper's
    combined equations (row 3 is the average of the two bogie bounce
    equations), which is why C+ and K+ are not symmetric.

    Parameters
    ----------
    vehicle : Vehicle
        With the beam carbody of two bending modes (the paper's).
    model : {'flexible', 'rigid'}

    Returns
    -------
    EquationsOfMotion

    Raises
    ------
    InputError
        The vehicle's carbody is modal data, or a beam with other than two
        bending modes: use :func:`physical_model`.
    """
    return _pm_model(vehicle, model, +1)


def antisymmetric_model(vehicle: Vehicle, model: Model = "flexible") -> EquationsOfMotion:
    """The antisymmetric system of eq. (22), printed matrices with misprints corrected.

    Coordinates p- of eq. (16): ``theta_c, T_3, (z_b1-z_b2)/2,
    (theta_b1+theta_b2)/2, (x_b1+x_b2)/2``; inputs eta1-, eta2- of eq. (18).

    Parameters
    ----------
    vehicle : Vehicle
        With the beam carbody of two bending modes (the paper's).
    model : {'flexible', 'rigid'}

    Returns
    -------
    EquationsOfMotion

    Raises
    ------
    InputError
        As for :func:`symmetric_model`.
    """
    return _pm_model(vehicle, model, -1)


def pm_transform(n_bending: int = 2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The change of coordinates and of equations of eqs. (15)-(18).

    Returns ``(S, W, U)`` such that the physical coordinates are
    ``q = S [p+; p-]``, the combined equations are ``W`` times the physical
    ones, and the per-axle inputs are ``eta = U [eta+; eta-]``.  Then
    ``W M S`` is block-diagonal with blocks M+ and M- (likewise C, K), and
    ``W R U`` is block-diagonal with blocks R (the ± systems decouple).

    The symmetric bending modes T_2, T_4, ... go to the + system and the
    antisymmetric T_3, T_5, ... to the - system.

    Parameters
    ----------
    n_bending : int
        Number of bending modes of the physical model (0 for the rigid one).

    Returns
    -------
    S : ndarray, shape (8 + n_bending, 8 + n_bending)
    W : ndarray, shape (8 + n_bending, 8 + n_bending)
    U : ndarray, shape (4, 4)
    """
    nc = 2 + n_bending
    n = nc + 6
    sym = [0, *range(2, nc, 2)]  # z_c, T_2, T_4, ...
    anti = [1, *range(3, nc, 2)]  # theta_c, T_3, ...
    zb1, tb1, xb1, zb2, tb2, xb2 = range(nc, nc + 6)
    cols = []
    for group, bogie in ((sym, ((1, 1), (1, -1), (1, -1))), (anti, ((1, -1), (1, 1), (1, 1)))):
        for i in group:
            col = np.zeros(n)
            col[i] = 1
            cols.append(col)
        for (a, b), (r1, r2) in zip(bogie, ((zb1, zb2), (tb1, tb2), (xb1, xb2)), strict=True):
            col = np.zeros(n)
            col[r1], col[r2] = a, b
            cols.append(col)
    S = np.column_stack(cols)
    W = S.T.copy()
    W[np.abs(S.T).sum(axis=1) == 2] /= 2  # bogie rows: average of the two bogie equations
    h = np.array([[1, 1, 1, 1], [1, -1, -1, 1], [1, 1, -1, -1], [1, -1, 1, -1]]) / 4.0
    U = np.linalg.inv(h)  # eqs. (17)-(18): [eta+; eta-] = h eta
    return S, W, U
