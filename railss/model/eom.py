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
* :func:`~railss.model.pm.symmetric_model` and
  :func:`~railss.model.pm.antisymmetric_model` write out the
  paper's printed matrices of eqs. (21)-(22), with the misprints corrected
  (see ``docs/model.rst``).  :func:`~railss.model.pm.pm_transform` maps one route onto the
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
from ..vehicle.carbody import POINT_NAMES, carbody_points, carbody_shape
from ..vehicle.modaldata import BeamCarbody
from ..vehicle.params import Vehicle
from .assembly import Units, geometry_units, suspension_values

__all__ = [
    "MODELS",
    "N_BENDING",
    "POINT_NAMES",
    "EquationsOfMotion",
    "carbody_points",
    "carbody_shape",
    "check_model",
    "model_bending",
    "physical_model",
    "resolve_models",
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

    @property
    def n_carbody(self) -> int:
        """Number of carbody coordinates (``z_c``, ``theta_c``, ``T_n``), the first ones."""
        return sum(1 for q in self.coordinates if q in ("z_c", "theta_c") or q.startswith("T_"))

    @property
    def n_equipment(self) -> int:
        """Number of equipment coordinates (``z_e1``, ...), the last ones."""
        return sum(1 for q in self.coordinates if q.startswith("z_e"))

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


def equipment_coordinates(n_equipment: int) -> tuple[str, ...]:
    """Names of the equipment coordinates, after the bogies': z_e1, z_e2, ..."""
    return tuple(f"z_e{i}" for i in range(1, 1 + n_equipment))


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

    Each equipment item (:mod:`railss.vehicle.equipment`) adds its absolute
    vertical displacement ``z_e<i>``, its mass on the diagonal of M and its
    mount, a spring ``k_e = m (2πf)²`` and a damper ``c_e = 2ζm(2πf)`` on the
    extension ``z_e - w(x)`` (eq. 1 at the item's ``x``).

    Coordinates: ``z_c, theta_c, T_2..T_{n+1}, z_b1, theta_b1, x_b1, z_b2,
    theta_b2, x_b2``, then ``z_e1, ...``; inputs ``eta1..eta4``; no actuator
    forces (:func:`railss.active.plant.actuated_model` adds them).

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
    k, c : ndarray, shape (4 + nb + ne,)
        Coefficients of the unit matrices (:func:`railss.model.assembly.suspension_values`).
    m : ndarray, shape (8 + nb + ne,)
        Diagonal of the mass matrix.

    Returns
    -------
    EquationsOfMotion
        As :func:`physical_model` gives it.
    """
    U = units.U.reshape(len(units.U), -1)
    n = units.n_dof
    K, C = (np.matmul(x, U).reshape(n, n) for x in (k, c))
    names = (
        *carbody_coordinates(units.n_bending),
        *BOGIE_COORDINATES,
        *equipment_coordinates(units.n_equipment),
    )
    return EquationsOfMotion(np.diag(m), C, K, k[3] * units.U_R, c[3] * units.U_R, names, AXLES)
