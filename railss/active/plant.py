r"""Actuators and sensors of an active suspension: the vehicle as a control plant.

Actuators (forces in N, collected in ``u``), which add ``Bf u`` to eqs. (7)-(14):

.. math::  \mathbf M \ddot{\mathbf q} + \mathbf C \dot{\mathbf q} + \mathbf K \mathbf q
           = \mathbf R \boldsymbol\eta + \mathbf P \dot{\boldsymbol\eta}
             + \mathbf B_f \mathbf u

* ``F_sec1``, ``F_sec2``: in parallel with the secondary suspension of bogie 1
  (front pivot, ``x = L/2 - a_c``) and bogie 2 (rear pivot, ``x = L/2 + a_c``).
  A positive force pushes the carbody up at the pivot and the bogie frame down
  (it adds to ``F_zci`` in eqs. 7 and 11): equal and opposite, so it excites
  the carbody's bounce, pitch and bending through the mode shapes at the pivot.
* ``F_x<pos>``: an ideal vertical point force on the carbody at ``x`` (from
  the front end), positive up, named like the output points
  (:func:`railss.model.statespace.point_signal`: ``F_x3p7`` at 3.7 m).

The force matrix comes by two routes, as the passive model does:
:func:`actuated_model` from the virtual work ``F δw(x)`` in physical
coordinates, :func:`actuated_pm_models` as modal forces in the printed ±
systems (eqs. 21-22), the secondary actuators through the force modes
``F_sec± = (F_sec1 ± F_sec2)/2`` of :func:`pm_force_modes`.

Measurable signals (:func:`sensor_rows`), per carbody point ``<pt>``:
``w_<pt>`` (displacement, m), ``v_<pt>`` (absolute vertical velocity, m/s),
``acc_<pt>`` (m/s²); then ``v_pivot1``, ``v_pivot2`` (carbody velocity above
each pivot), ``d_sec1``, ``d_sec2`` (secondary deflection, carbody at the
pivot minus bogie bounce, m) and ``acc_bogie1``, ``acc_bogie2`` (bogie bounce
acceleration).  :func:`plant_matrices` gives the plant as arrays and
:func:`plant` as a named :class:`control.StateSpace`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import control as ct

from ..errors import InputError
from ..model.eom import EquationsOfMotion, model_bending, physical_model
from ..model.pm import antisymmetric_model, symmetric_model
from ..model.statespace import first_order, point_signal
from ..vehicle.argument import as_vehicle
from ..vehicle.beam import beam_modes
from ..vehicle.carbody import carbody_points, carbody_shape, profile_grid
from ..vehicle.params import Vehicle
from .actuator import actuated_arrays, as_actuator

__all__ = [
    "PIVOT_SIGNALS",
    "SECONDARY_ACTUATORS",
    "PlantMatrices",
    "actuated_model",
    "actuated_pm_models",
    "actuator_points",
    "force_rows",
    "plant",
    "plant_matrices",
    "pm_force_modes",
    "sensor_rows",
]

SECONDARY_ACTUATORS = ("F_sec1", "F_sec2")
"""The actuators in parallel with the secondary suspension of bogies 1 and 2."""

PIVOT_SIGNALS = ("v_pivot1", "v_pivot2", "d_sec1", "d_sec2", "acc_bogie1", "acc_bogie2")
"""The measurable signals at the pivots, after the per-point ones."""


def _pivots(v: Vehicle) -> list[float]:
    # as in railss.model.eom.physical_model (not the 12-digit labels of carbody_points)
    return [v.L / 2 - v.a_c, v.L / 2 + v.a_c]


def actuator_points(vehicle: Vehicle, actuators_x=()) -> list[tuple[str, float]]:
    """Names and positions of the carbody point actuators.

    Parameters
    ----------
    vehicle : Vehicle
    actuators_x : float or iterable of float
        Positions from the front end, m, each in [0, L] and all different;
        ``None`` or empty for none.

    Returns
    -------
    list of (str, float)
        ``("F_x<pos>", x)`` per actuator (``F_x3p7`` at 3.7 m).

    Raises
    ------
    InputError
        For a position out of range, not a number, or given twice; named
        ``controller`` (value ``output F_x<pos>``) for one outside the
        samples of modal data.
    """
    if actuators_x is None or np.size(actuators_x) == 0:
        return []
    try:
        points = carbody_points(vehicle, x=actuators_x)
    except InputError as exc:
        raise InputError("actuators_x", exc.value, exc.rule) from None
    out = [(f"F_{point_signal(label)}", value) for label, value in points]
    names = [name for name, _ in out]
    grid = profile_grid(vehicle, 2)
    for name, value in out:
        if names.count(name) > 1:
            raise InputError("actuators_x", value, "must not repeat a position")
        if not grid[0] - 1e-9 * vehicle.L <= value <= grid[-1] + 1e-9 * vehicle.L:
            rule = (
                f"is an actuator at x = {value:g} m, outside the samples of "
                f"{vehicle.carbody.name} ({grid[0]:g} to {grid[-1]:g} m from the front end)"
            )
            raise InputError("controller", f"output {name}", rule)
    return out


def force_rows(
    vehicle: Vehicle, n_bending: int | None = None, actuators_x=()
) -> tuple[np.ndarray, tuple]:
    """The force matrix Bf in physical coordinates, from the virtual work.

    A force ``F`` pushing the carbody up at ``x`` does the virtual work
    ``F δw(x)``, so its column on the carbody coordinates is the row of
    :func:`railss.model.eom.carbody_shape` at ``x`` (eq. 1); a secondary actuator
    also pushes bogie i down: ``-1`` on ``z_bi`` (eq. 11).

    Parameters
    ----------
    vehicle : Vehicle
    n_bending : int, optional
        Number of flexible modes (0 for the rigid carbody); the vehicle's
        carbody by default.
    actuators_x : iterable of float
        Positions of the carbody point actuators (see :func:`actuator_points`).

    Returns
    -------
    Bf : ndarray, shape (8 + n_bending + n_equipment, 2 + len(actuators_x))
        Columns ``F_sec1, F_sec2, F_x...`` over the coordinates of
        :func:`railss.model.eom.physical_model`.
    names : tuple of str
    """
    v = vehicle
    n_bending = model_bending("flexible", v, n_bending)
    nc = 2 + n_bending
    points = actuator_points(v, actuators_x)
    pivots = _pivots(v)
    Bf = np.zeros((nc + 6 + len(v.equipment), 2 + len(points)))
    Bf[:nc] = carbody_shape(v, [*pivots, *(p[1] for p in points)], n_bending).T
    Bf[nc, 0] = Bf[nc + 3, 1] = -1.0  # z_b1, z_b2: the reaction on the bogie frames
    return Bf, (*SECONDARY_ACTUATORS, *(p[0] for p in points))


def actuated_model(
    vehicle: Vehicle | None = None,
    model: str = "flexible",
    *,
    n_bending: int | None = None,
    actuators_x=(),
) -> EquationsOfMotion:
    """The physical model of :func:`railss.model.eom.physical_model` with the actuator forces.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    model : {'flexible', 'rigid'}
    n_bending : int, optional
        Flexible carbody modes; the vehicle's carbody by default.
    actuators_x : iterable of float
        Positions of carbody point actuators, m from the front end.

    Returns
    -------
    EquationsOfMotion
        With ``Bf`` of :func:`force_rows`; forces ``F_sec1, F_sec2, F_x...``.
    """
    vehicle = as_vehicle(vehicle)
    nb = model_bending(model, vehicle, n_bending)
    Bf, names = force_rows(vehicle, nb, actuators_x)
    return replace(physical_model(vehicle, model, n_bending=nb), Bf=Bf, force_names=names)


def _pm_forces(v: Vehicle, sign: int, actuators_x) -> tuple[np.ndarray, tuple[str, ...]]:
    # Rows of the printed ± equations; beam coordinate xi from the rear end (eq. 1).
    points = actuator_points(v, actuators_x)
    xi = np.array([v.L / 2 + v.a_c, *(v.L - p[1] for p in points)])  # front pivot first
    X = beam_modes(v.L, 2).shape(xi)[0 if sign > 0 else 1]  # X_2 (even) or X_3 (odd)
    Bf = np.zeros((5, len(xi)))
    Bf[0] = 1.0 if sign > 0 else xi - v.L / 2  # bounce: 1; pitch: lever arm ahead of centre
    Bf[1] = X
    Bf[:2, 0] *= 2  # F_sec1 at l1 and F_sec2 at l2 add up (X_2 even, X_3 and the arm odd)
    Bf[2, 0] = -1.0  # row 3 is half the sum (difference) of the two bogie bounce equations
    tag = "plus" if sign > 0 else "minus"
    return Bf, (f"F_sec_{tag}", *(p[0] for p in points))


def actuated_pm_models(
    vehicle: Vehicle | None = None, model: str = "flexible", *, actuators_x=()
) -> tuple[EquationsOfMotion, EquationsOfMotion]:
    """The printed ± systems (eqs. 21-22) with the actuators as modal forces.

    The + system is driven by ``F_sec_plus = (F_sec1 + F_sec2)/2``: the column
    ``(2, 2 X_2(l_1), -1, 0, 0)``; the - system by ``F_sec_minus = (F_sec1 -
    F_sec2)/2``: ``(2 a_c, 2 X_3(l_1), -1, 0, 0)``.  A point force at ``xi``
    (from the rear end) drives both: ``(1, X_2(xi), 0, 0, 0)`` and
    ``(xi - L/2, X_3(xi), 0, 0, 0)``.  The rigid carbody drops the second row.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    model : {'flexible', 'rigid'}
    actuators_x : iterable of float
        Positions of carbody point actuators, m from the front end.

    Returns
    -------
    plus, minus : EquationsOfMotion
        Forces ``F_sec_plus, F_x...`` and ``F_sec_minus, F_x...``.
    """
    vehicle = as_vehicle(vehicle)
    out = []
    for sign, passive in ((1, symmetric_model), (-1, antisymmetric_model)):
        eom = passive(vehicle, model)
        Bf, names = _pm_forces(vehicle, sign, actuators_x)
        if eom.n_dof == 4:  # rigid carbody: no bending coordinate
            Bf = Bf[[0, 2, 3, 4]]
        out.append(replace(eom, Bf=Bf, force_names=names))
    return out[0], out[1]


def pm_force_modes(n_points: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """The force modes of the ± systems, like eqs. (17)-(18) for the track.

    With ``u = [F_sec1, F_sec2, F_x...]`` (``n_points`` carbody actuators),
    ``G+ u = [F_sec_plus, F_x...]`` and ``G- u = [F_sec_minus, F_x...]``; with
    ``(S, W, U)`` of :func:`railss.model.eom.pm_transform`,
    ``W Bf = [Bf+ G+; Bf- G-]``.

    Parameters
    ----------
    n_points : int
        Number of carbody point actuators.

    Returns
    -------
    G_plus, G_minus : ndarray, shape (1 + n_points, 2 + n_points)
    """
    out = []
    for sign in (1, -1):
        G = np.zeros((1 + n_points, 2 + n_points))
        G[0, :2] = 0.5, 0.5 * sign
        G[1:, 2:] = np.eye(n_points)
        out.append(G)
    return out[0], out[1]


def sensor_rows(
    vehicle: Vehicle, eom: EquationsOfMotion, points
) -> tuple[tuple[str, ...], np.ndarray, np.ndarray, np.ndarray]:
    """The measurable signals as combinations of q, q' and q''.

    Each signal is ``y = Sq q + Sv q' + Sa q''`` (physical coordinates).

    Parameters
    ----------
    vehicle : Vehicle
    eom : EquationsOfMotion
        A physical model (:func:`actuated_model`).
    points : list of (str, float)
        Carbody points from :func:`railss.model.eom.carbody_points`.

    Returns
    -------
    names : tuple of str
        ``w_<pt>, v_<pt>, acc_<pt>`` per point, then :data:`PIVOT_SIGNALS`.
    Sq, Sv, Sa : ndarray, shape (len(names), n)
    """
    n, nb = eom.n_dof, eom.n_carbody - 2
    nc = 2 + nb
    pivots = _pivots(vehicle)
    phi = carbody_shape(vehicle, [p[1] for p in points], nb)
    phi_pivot = carbody_shape(vehicle, pivots, nb)
    zb = [eom.coordinates.index("z_b1"), eom.coordinates.index("z_b2")]
    p = 3 * len(points) + 6
    Sq, Sv, Sa = np.zeros((p, n)), np.zeros((p, n)), np.zeros((p, n))
    names = []
    for k, (label, _) in enumerate(points):
        suffix = point_signal(label)
        names += [f"w_{suffix}", f"v_{suffix}", f"acc_{suffix}"]
        Sq[3 * k, :nc] = Sv[3 * k + 1, :nc] = Sa[3 * k + 2, :nc] = phi[k]
    r = 3 * len(points)
    for i in range(2):
        Sv[r + i, :nc] = phi_pivot[i]  # v_pivot_i
        Sq[r + 2 + i, :nc] = phi_pivot[i]  # d_sec_i = w(pivot_i) - z_bi
        Sq[r + 2 + i, zb[i]] = -1.0
        Sa[r + 4 + i, zb[i]] = 1.0  # acc_bogie_i
    return (*names, *PIVOT_SIGNALS), Sq, Sv, Sa


@dataclass(frozen=True, eq=False)
class PlantMatrices:
    """A named state-space realization ``x' = A x + B u``, ``y = C x + D u`` as arrays.

    Parameters
    ----------
    A, B, C, D : ndarray
        The realization.
    inputs, outputs, states : tuple of str
        Signal names.
    name : str
        System name for python-control.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    states: tuple[str, ...]
    name: str = "railss_plant"

    def __post_init__(self) -> None:
        for key in "ABCD":
            a = np.array(getattr(self, key), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, key, a)
        for key in ("inputs", "outputs", "states"):
            object.__setattr__(self, key, tuple(getattr(self, key)))

    def select(self, inputs=None, outputs=None) -> PlantMatrices:
        """The subsystem from some inputs to some outputs, by name.

        Parameters
        ----------
        inputs, outputs : iterable of str, optional
            Signal names, in the order wanted; all of them when omitted.

        Returns
        -------
        PlantMatrices
            Same states.

        Raises
        ------
        InputError
            For a name the system does not have.
        """
        i = self._indices("input", self.inputs, inputs)
        o = self._indices("output", self.outputs, outputs)
        return replace(
            self,
            B=self.B[:, i],
            C=self.C[o],
            D=self.D[np.ix_(o, i)],
            inputs=tuple(self.inputs[k] for k in i),
            outputs=tuple(self.outputs[k] for k in o),
        )

    @staticmethod
    def _indices(kind: str, have: tuple[str, ...], want) -> list[int]:
        if want is None:
            return list(range(len(have)))
        want = [want] if isinstance(want, str) else list(want)
        for name in want:
            if name not in have:
                raise InputError(kind, name, f"must be one of {', '.join(have)}")
        return [have.index(name) for name in want]

    def statespace(self) -> ct.StateSpace:
        """The same system as a named :class:`control.StateSpace`.

        Returns
        -------
        control.StateSpace
        """
        import control as ct

        return ct.ss(
            self.A.copy(), self.B.copy(), self.C.copy(), self.D.copy(),
            inputs=list(self.inputs), outputs=list(self.outputs), states=list(self.states),
            name=self.name,
        )  # fmt: skip


def plant_matrices(
    vehicle: Vehicle | None = None,
    model: str = "flexible",
    *,
    at=None,
    x=None,
    actuators_x=(),
    n_bending: int | None = None,
    actuator=None,
) -> PlantMatrices:
    """The plant of :func:`plant` as arrays (the numeric core).

    With the state ``[q; q']`` of :func:`railss.model.statespace.first_order` and
    ``q'' = M⁻¹(-K q - C q' + R η + P η' + Bf u)``, the signals
    ``y = Sq q + Sv q' + Sa q''`` of :func:`sensor_rows` have
    ``C = [Sq, Sv] + Sa [-M⁻¹K, -M⁻¹C]`` and ``D = Sa M⁻¹ [R, P, Bf]``.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    model : {'flexible', 'rigid'}
    at : iterable of str, optional
        Named points (``front``, ``centre``, ``rear``).
    x : iterable of float, optional
        Positions from the front end, m.  With neither ``at`` nor ``x`` the
        three named points are used.
    actuators_x : iterable of float
        Positions of carbody point actuators, m from the front end.
    n_bending : int, optional
        Flexible carbody modes; the vehicle's carbody by default.
    actuator : None, float, Actuator or LTI system, optional
        Actuator dynamics (:mod:`railss.active.actuator`): the force inputs
        become commands, followed by the actuator model's states (named
        ``<force>_act<i>``, last).

    Returns
    -------
    PlantMatrices
    """
    vehicle = as_vehicle(vehicle)
    eom = actuated_model(vehicle, model, n_bending=n_bending, actuators_x=actuators_x)
    points = carbody_points(vehicle, at, x)
    A, B = first_order(eom, forces=True)
    names, Sq, Sv, Sa = sensor_rows(vehicle, eom, points)
    n = eom.n_dof
    C, D = np.hstack([Sq, Sv]) + Sa @ A[n:], Sa @ B[n:]
    states = (*eom.coordinates, *(f"{q}_dot" for q in eom.coordinates))
    act = as_actuator(actuator)
    if act is not None:
        cols = range(8, 8 + len(eom.force_names))
        A, B, C, D = actuated_arrays(A, B, C, D, cols, act)
        states += tuple(f"{f}_act{i}" for f in eom.force_names for i in range(act.n_states))
    return PlantMatrices(
        A,
        B,
        C,
        D,
        inputs=(*eom.inputs, *(f"{u}_dot" for u in eom.inputs), *eom.force_names),
        outputs=names,
        states=states,
        name=f"railss_{model}_plant",
    )


def plant(
    vehicle: Vehicle | None = None,
    model: str = "flexible",
    *,
    at=None,
    x=None,
    actuators_x=(),
    n_bending: int | None = None,
    actuator=None,
) -> ct.StateSpace:
    """The vehicle with its actuators and sensors as a python-control system.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    model : {'flexible', 'rigid'}
    at : iterable of str, optional
        Named points (``front``, ``centre``, ``rear``).
    x : iterable of float, optional
        Positions from the front end, m.  With neither ``at`` nor ``x`` the
        three named points are used.
    actuators_x : iterable of float
        Positions of carbody point actuators, m from the front end.
    n_bending : int, optional
        Flexible carbody modes; the vehicle's carbody by default.
    actuator : None, float, Actuator or LTI system, optional
        Actuator dynamics: the force inputs are then commands
        (:func:`plant_matrices`).

    Returns
    -------
    control.StateSpace
        Inputs ``eta1..eta4`` (m), ``eta1_dot..eta4_dot`` (m/s), ``F_sec1,
        F_sec2, F_x...`` (N); outputs ``w_<pt>, v_<pt>, acc_<pt>`` per point,
        then ``v_pivot1, v_pivot2, d_sec1, d_sec2, acc_bogie1, acc_bogie2``;
        states ``<coordinate>`` and ``<coordinate>_dot``.
    """
    return plant_matrices(
        vehicle, model, at=at, x=x, actuators_x=actuators_x, n_bending=n_bending,
        actuator=actuator,
    ).statespace()  # fmt: skip
