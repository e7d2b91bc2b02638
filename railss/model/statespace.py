"""First-order (state-space) form of the equations of motion, and python-control views.

The numeric core works on plain arrays (:func:`first_order`, :func:`output_rows`);
:func:`vehicle_system` and :func:`pm_systems` wrap them into
:class:`control.StateSpace` objects with meaningful signal names at the API
boundary:

* inputs ``eta1..eta4`` (track displacement under axle j, m; axle 1 leads) and
  ``eta1_dot..eta4_dot`` (the same as velocities, m/s);
* outputs ``w_<point>`` and ``acc_<point>`` (carbody vertical displacement, m,
  and acceleration, m/s², at each requested point), then the coordinates;
* states ``<coordinate>`` and ``<coordinate>_dot``.

The state is ``x = [q; q']`` and the input is ``u = [eta; eta']``::

    x' = [[0, I], [-M⁻¹K, -M⁻¹C]] x + [[0, 0], [M⁻¹R, M⁻¹P]] u
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import control as ct

from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle
from .eom import EquationsOfMotion, carbody_points, carbody_shape, physical_model
from .pm import antisymmetric_model, symmetric_model

__all__ = ["first_order", "output_rows", "pm_systems", "point_signal", "vehicle_system"]


def first_order(eom: EquationsOfMotion, *, forces: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """State and input matrices (A, B) of the first-order form, inputs [eta; eta'].

    Parameters
    ----------
    eom : EquationsOfMotion
    forces : bool
        Also the columns of the actuator forces: inputs ``[eta; eta'; u]``
        with ``B = [[0, 0, 0], [M⁻¹R, M⁻¹P, M⁻¹Bf]]``.

    Returns
    -------
    A : ndarray, shape (2n, 2n)
        ``[[0, I], [-M⁻¹K, -M⁻¹C]]`` for the state ``[q; q']``.
    B : ndarray, shape (2n, 2m) or (2n, 2m + f)
    """
    n, m = eom.n_dof, eom.R.shape[1]
    f = eom.Bf.shape[1] if forces else 0
    Minv = np.diag(1.0 / np.diag(eom.M)) if _is_diagonal(eom.M) else np.linalg.inv(eom.M)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -Minv @ eom.K
    A[n:, n:] = -Minv @ eom.C
    B = np.zeros((2 * n, 2 * m + f))
    B[n:, :m] = Minv @ eom.R
    B[n:, m : 2 * m] = Minv @ eom.P
    if f:
        B[n:, 2 * m :] = Minv @ eom.Bf
    return A, B


def _is_diagonal(M: np.ndarray) -> bool:
    return np.count_nonzero(M - np.diag(np.diag(M))) == 0


def output_rows(
    eom: EquationsOfMotion, A: np.ndarray, B: np.ndarray, shape: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Output maps for displacement and acceleration of linear combinations of q.

    Parameters
    ----------
    eom : EquationsOfMotion
    A, B : ndarray
        From :func:`first_order`.
    shape : ndarray, shape (p, nc)
        Rows acting on the first ``nc`` coordinates (the carbody ones, from
        :func:`railss.model.eom.carbody_shape`).

    Returns
    -------
    C_w, D_w, C_a, D_a : ndarray
        ``w = C_w x + D_w u`` and ``w'' = C_a x + D_a u``.
    """
    n = eom.n_dof
    rows = np.zeros((shape.shape[0], n))
    rows[:, : shape.shape[1]] = shape
    C_w = np.hstack([rows, np.zeros_like(rows)])
    D_w = np.zeros((rows.shape[0], B.shape[1]))
    C_a = rows @ A[n:]
    D_a = rows @ B[n:]
    return C_w, D_w, C_a, D_a


def point_signal(label: str) -> str:
    """A signal-name suffix for a point label: ``front`` or ``x3p7`` for ``x=3.7``.

    Parameters
    ----------
    label : str
        A label from :func:`railss.model.eom.carbody_points`.

    Returns
    -------
    str
        The label with ``x=`` → ``x``, ``.`` → ``p`` and ``-`` → ``m``.
    """
    return label.replace("x=", "x").replace(".", "p").replace("-", "m")


def vehicle_system(
    vehicle: Vehicle | None = None,
    model: str = "flexible",
    *,
    at=None,
    x=None,
    coordinates: bool = True,
    n_bending: int | None = None,
) -> ct.StateSpace:
    """The whole vehicle as a python-control system with per-axle inputs.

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
    coordinates : bool
        Also output the generalized coordinates (physical, see
        :func:`railss.model.eom.physical_model`).
    n_bending : int, optional
        Flexible carbody modes (:func:`railss.model.eom.model_bending`); the
        vehicle's carbody by default.

    Returns
    -------
    control.StateSpace
        Inputs ``eta1..eta4, eta1_dot..eta4_dot``; outputs ``w_<pt>``,
        ``acc_<pt>`` per point, then the coordinates.
    """
    import control as ct

    vehicle = as_vehicle(vehicle)
    eom = physical_model(vehicle, model, n_bending=n_bending)
    points = carbody_points(vehicle, at, x)
    nb = eom.n_carbody - 2
    A, B = first_order(eom)
    shape = carbody_shape(vehicle, [p[1] for p in points], nb)
    C_w, D_w, C_a, D_a = output_rows(eom, A, B, shape)
    Cs = [np.vstack([C_w[i : i + 1], C_a[i : i + 1]]) for i in range(len(points))]
    Ds = [np.vstack([D_w[i : i + 1], D_a[i : i + 1]]) for i in range(len(points))]
    outputs = [f"{k}_{point_signal(p[0])}" for p in points for k in ("w", "acc")]
    if coordinates:
        n = eom.n_dof
        Cs.append(np.hstack([np.eye(n), np.zeros((n, n))]))
        Ds.append(np.zeros((n, B.shape[1])))
        outputs += list(eom.coordinates)
    C = np.vstack(Cs) if Cs else np.zeros((0, A.shape[0]))
    D = np.vstack(Ds) if Ds else np.zeros((0, B.shape[1]))
    return ct.ss(
        A,
        B,
        C,
        D,
        inputs=[*eom.inputs, *(f"{u}_dot" for u in eom.inputs)],
        outputs=outputs,
        states=[*eom.coordinates, *(f"{q}_dot" for q in eom.coordinates)],
        name=f"railss_{model}",
    )


def pm_systems(
    vehicle: Vehicle | None = None, model: str = "flexible"
) -> tuple[ct.StateSpace, ct.StateSpace]:
    """The symmetric and antisymmetric systems (eqs. 21-22) as python-control objects.

    Inputs are the excitation modes of eqs. (17)-(18) and their velocities
    (``eta1_plus, eta2_plus, eta1_plus_dot, eta2_plus_dot``, likewise
    ``minus``); outputs are the coordinates p± of eqs. (15)-(16).

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    model : {'flexible', 'rigid'}

    Returns
    -------
    plus, minus : control.StateSpace
    """
    import control as ct

    vehicle = as_vehicle(vehicle)
    out = []
    for eom in (symmetric_model(vehicle, model), antisymmetric_model(vehicle, model)):
        A, B = first_order(eom)
        n, m = eom.n_dof, 2
        C = np.hstack([np.eye(n), np.zeros((n, n))])
        out.append(
            ct.ss(
                A,
                B,
                C,
                np.zeros((n, 2 * m)),
                inputs=[*eom.inputs, *(f"{u}_dot" for u in eom.inputs)],
                outputs=list(eom.coordinates),
                states=[*eom.coordinates, *(f"{q}_dot" for q in eom.coordinates)],
                name=f"railss_{model}_{eom.inputs[0].split('_')[1]}",
            )
        )
    return out[0], out[1]
