"""A vehicle prepared once: one immutable model per (vehicle, model), its results kept on it.

A public entry point checks its :class:`~railss.vehicle.params.Vehicle` once
and takes its :class:`PreparedModel` from :func:`prepare`; every stage below
the public layer takes that object and no vehicle.  What the model stage
derives (the unit matrices of the geometry, the equations of motion of
eqs. 7-14, their first-order form, the poles and residues of eqs. 21-22, the
shape rows of eq. 1 at the requested points) are ``cached_property`` values
of the object; what later stages derive (a weighting's spectral model, a
closed loop with its actuators, the rows of a profile grid) they attach
through :meth:`~railss.model.memo.Derived.derived`, so that this module
imports no later stage.  The prepared models live in the one bounded memo
:data:`railss.model.memo.MEMO`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..vehicle.carbody import carbody_shape
from ..vehicle.params import Vehicle
from .assembly import Units, geometry_units, suspension_values
from .eom import EquationsOfMotion, check_model, model_bending, unit_model
from .memo import MEMO, Derived
from .poles import StackPoles, stack_poles
from .statespace import first_order

__all__ = ["PreparedModel", "prepare"]


@dataclass(frozen=True, eq=False)
class PreparedModel(Derived):
    """Everything about one (vehicle, model) that no speed, track or weighting changes.

    Parameters
    ----------
    vehicle : Vehicle
        A checked vehicle (the public function's argument).
    model : {'flexible', 'rigid'}
        The carbody model, checked.
    n_bending : int
        Flexible modes of the model (:func:`railss.model.eom.model_bending`).
    """

    vehicle: Vehicle
    model: str
    n_bending: int

    @property
    def n_carbody(self) -> int:
        """Carbody coordinates: z_c, theta_c and the flexible modes."""
        return 2 + self.n_bending

    @cached_property
    def units(self) -> Units:
        """The unit matrices of the geometry (:func:`railss.model.assembly.geometry_units`)."""
        return geometry_units(self.vehicle, self.n_bending)

    @cached_property
    def suspension(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(k, c, m)`` of :func:`railss.model.assembly.suspension_values`, one row each."""
        return suspension_values([self.vehicle], self.n_bending)

    @cached_property
    def eom(self) -> EquationsOfMotion:
        """The equations of motion, as :func:`railss.model.eom.physical_model` gives them."""
        k, c, m = self.suspension
        return unit_model(self.units, k[0], c[0], m[0])

    @cached_property
    def first_order(self) -> tuple[np.ndarray, np.ndarray]:
        """``(A, B)`` of :func:`railss.model.statespace.first_order` (inputs η, η')."""
        return first_order(self.eom)

    @cached_property
    def poles(self) -> StackPoles:
        """Poles and residues by the ± split where exact (:func:`railss.model.poles.stack_poles`).

        Raises
        ------
        numpy.linalg.LinAlgError, FloatingPointError
            As :func:`~railss.model.poles.stack_poles`; nothing is kept then.
        """
        return stack_poles(self.units, *self.suspension)

    def shapes(self, x) -> np.ndarray:
        """Shape rows ``phi(x)`` of eq. (1) at positions x from the front end (kept, read-only).

        Parameters
        ----------
        x : array_like of float
            Positions, m.

        Returns
        -------
        ndarray, shape (len(x), n_carbody)
            :func:`railss.vehicle.carbody.carbody_shape` of the model's modes.
        """
        x = tuple(np.atleast_1d(np.asarray(x, dtype=float)).tolist())
        return self.derived(("shapes", x), lambda: _rows(self, x))


def _rows(pm: PreparedModel, x: tuple[float, ...]) -> np.ndarray:
    phi = carbody_shape(pm.vehicle, x, pm.n_bending)
    phi.flags.writeable = False
    return phi


def prepare(vehicle: Vehicle, model: str = "flexible") -> PreparedModel:
    """The prepared model of a checked vehicle, from the one memo (made on first use).

    Parameters
    ----------
    vehicle : Vehicle
        Checked by the public function that calls this
        (:func:`railss.vehicle.argument.as_vehicle`).
    model : {'flexible', 'rigid'}

    Returns
    -------
    PreparedModel
        The same object for equal (vehicle, model) while it stays in
        :data:`railss.model.memo.MEMO`.
    """
    model = check_model(model)
    return MEMO.get(("prepared", vehicle, model), lambda: new_model(vehicle, model))


def new_model(vehicle: Vehicle, model: str = "flexible") -> PreparedModel:
    """A prepared model that is not kept in the memo (the many vehicles of a sweep).

    Parameters
    ----------
    vehicle : Vehicle
    model : {'flexible', 'rigid'}

    Returns
    -------
    PreparedModel
    """
    model = check_model(model)
    return PreparedModel(vehicle, model, model_bending(model, vehicle))
