r"""The physical model's matrices as sums of unit matrices, for many vehicles at once.

For a fixed geometry (the carbody length ``L``, the pivot and axle half-distances
``a_c``, ``a_b``, the link heights ``h_c``, ``h_b`` and the carbody's flexible
modes) every spring element of eqs. (8)-(14) has a fixed relative
displacement ``g·q - h·eta``; it adds ``2k gᵀg`` to K and ``2k gᵀh`` to R
(dampers likewise to C and P).  So K, C, R and P are *linear* in the
suspension parameters and the modal values:

.. math::  \mathbf K = \sum_i k_i \mathbf U_i, \qquad
           \mathbf C = \sum_i c_i \mathbf U_i, \qquad
           \mathbf R = k_{zb} \mathbf U_R, \qquad \mathbf P = c_{zb} \mathbf U_R,

with ``k = (k_zc, k_thc, k_xc, k_zb, k_m2, k_m3, ..., k_e1, ...)`` and the
unit matrices ``U_i`` of one geometry (:func:`geometry_units`, kept in the memo
of :mod:`railss.model.memo`).  An equipment item (:mod:`railss.vehicle.equipment`)
adds a coordinate ``z_e`` after the bogies' and a unit ``g gᵀ`` with
``g = e_ze - φ(x)``, the mount's extension (φ the carbody's row of eq. 1 at the
item's x), weighted by its mount stiffness ``k_e = m (2πf)²`` and damping
``c_e = 2ζm(2πf)``; its position is part of the geometry.  The mass matrix is
diagonal.  :func:`suspension_values` gathers the coefficients of a list of
vehicles as arrays, so that a stack of vehicles of one geometry is
assembled by one matrix product; :func:`railss.model.eom.physical_model` is the
one-vehicle case.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass

import numpy as np

from ..vehicle.beam import beam_modes
from ..vehicle.carbody import carbody_shape
from ..vehicle.modaldata import BeamCarbody
from ..vehicle.params import Vehicle
from .memo import MEMO, Derived

__all__ = ["Units", "geometry_key", "geometry_units", "suspension_values"]

SUSPENSION = ("zc", "thc", "xc", "zb")
"""The suspension elements of eqs. (8), (9), (10) and (14), in the order of the units."""


def geometry_key(vehicle: Vehicle, n_bending: int) -> tuple:
    """What fixes the unit matrices: ``(L, a_c, a_b, h_c, h_b, carbody, x_e, n_bending)``.

    ``x_e`` is the tuple of the equipment items' positions (empty without).

    Parameters
    ----------
    vehicle : Vehicle
    n_bending : int
        Flexible modes of the model (0 for the rigid carbody).

    Returns
    -------
    tuple
        Hashable; vehicles with equal keys share :func:`geometry_units`.
    """
    v = vehicle
    x_e = tuple(item.x for item in v.equipment)
    return (v.L, v.a_c, v.a_b, v.h_c, v.h_b, v.carbody, x_e, int(n_bending))


@dataclass(frozen=True, eq=False)
class Units(Derived):
    """Unit matrices of one geometry (see the module docstring).

    Parameters
    ----------
    key : tuple
        The :func:`geometry_key`.
    U : ndarray, shape (4 + nb + ne, n, n)
        ``K = Σ_i k_i U_i`` for ``k = (k_zc, k_thc, k_xc, k_zb, k_m..., k_e...)``
        (``ne`` equipment items).
    U_R : ndarray, shape (n, 4)
        ``R = k_zb U_R`` and ``P = c_zb U_R``.
    """

    key: tuple
    U: np.ndarray
    U_R: np.ndarray

    @property
    def n_bending(self) -> int:
        """Flexible modes of the model."""
        return self.key[-1]

    @property
    def n_equipment(self) -> int:
        """Equipment items of the model, each one degree of freedom after the bogies'."""
        return len(self.key[-2])

    @property
    def n_dof(self) -> int:
        """Degrees of freedom, ``8 + n_bending + n_equipment``."""
        return self.U.shape[1]


def geometry_units(vehicle: Vehicle, n_bending: int) -> Units:
    """The unit matrices of a vehicle's geometry, from the energy expressions (kept in the memo).

    Parameters
    ----------
    vehicle : Vehicle
        Any vehicle of the geometry.
    n_bending : int
        Flexible modes of the model (0 for the rigid carbody).

    Returns
    -------
    Units
        The same object for every vehicle of one :func:`geometry_key`, while it
        stays in :data:`railss.model.memo.MEMO`.
    """
    key = geometry_key(vehicle, n_bending)
    return MEMO.get(("units", key), lambda: _units(vehicle, key))


def _units(vehicle: Vehicle, key: tuple) -> Units:
    L, a_c, a_b, h_c, h_b, _, x_e, nb = key
    ne = len(x_e)
    n, nc = 8 + nb + ne, 2 + nb
    U = np.zeros((4 + nb + ne, n, n))
    U_R = np.zeros((n, 4))
    U[4 + np.arange(nb), 2 + np.arange(nb), 2 + np.arange(nb)] = 1.0  # modal k_mn, c_mn
    pivots = np.array([L / 2 - a_c, L / 2 + a_c])  # bogie 1 at the front: s = +a_c
    w_rows = carbody_shape(vehicle, pivots, nb)
    slope_rows = carbody_shape(vehicle, pivots, nb, derivative=1)
    eye = np.eye(n)
    for i in range(2):
        z_b, theta_b, x_b = eye[nc + 3 * i : nc + 3 * i + 3]
        w, slope = np.zeros(n), np.zeros(n)
        w[:nc], slope[:nc] = w_rows[i], slope_rows[i]
        elements = (
            (0, w - z_b),  # eq. (8)
            (1, slope - theta_b),  # eq. (9)
            (2, x_b + h_b * theta_b + h_c * slope),  # eq. (10)
            (3, z_b + a_b * theta_b),  # eq. (14), leading axle 2i
            (3, z_b - a_b * theta_b),  # trailing axle 2i + 1
        )
        for e, g in elements:
            U[e] += 2 * np.multiply.outer(g, g)
        U_R[:, 2 * i] += 2 * (z_b + a_b * theta_b)
        U_R[:, 2 * i + 1] += 2 * (z_b - a_b * theta_b)
    if ne:  # each mount's extension z_e - w(x): one spring k_e (not a pair)
        g = np.zeros((ne, n))
        g[:, :nc] = -carbody_shape(vehicle, np.array(x_e), nb)
        g[np.arange(ne), nc + 6 + np.arange(ne)] = 1.0
        U[4 + nb :] = g[:, :, None] * g[:, None, :]
    for a in (U, U_R):
        a.setflags(write=False)
    return Units(key, U, U_R)


_COLUMNS = ("k_zc", "k_thc", "k_xc", "k_zb", "c_zc", "c_thc", "c_xc", "c_zb")
_COLUMNS += ("m_c", "J_c", "m_b", "J_b", "EI", "zeta_s", "L", "L")
_FIELDS = operator.attrgetter(*_COLUMNS)
_MASS_COLUMNS = [8, 9, 10, 11, 10, 10, 11, 10]  # m_c, J_c, then m_b, J_b, m_b for each bogie


def suspension_values(
    vehicles: list[Vehicle], n_bending: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Coefficients of the unit matrices and the mass diagonal of each vehicle.

    Parameters
    ----------
    vehicles : list of Vehicle
        Of one geometry (:func:`geometry_key`).
    n_bending : int
        Flexible modes of the model.

    Returns
    -------
    k, c : ndarray, shape (n_vehicles, 4 + n_bending + n_equipment)
        ``(k_zc, k_thc, k_xc, k_zb, k_m..., k_e...)`` and the dampers likewise
        (the modal values of eq. 5 for the beam, ``m ω²`` and ``2 ζ m ω``
        for modal data, as :meth:`railss.vehicle.params.Vehicle.modal_stiffness`;
        the mounts' ``k_e = m (2πf)²`` and ``c_e = 2ζm(2πf)``).
    m : ndarray, shape (n_vehicles, 8 + n_bending + n_equipment)
        Diagonal of M: ``m_c, J_c, m_m..., m_b, J_b, m_b, m_b, J_b, m_b, m_e...``.
    """
    a = np.array([_FIELDS(v) for v in vehicles], dtype=float).reshape(-1, len(_COLUMNS))
    nv, nb = len(a), n_bending
    k, c = np.empty((nv, 4 + nb)), np.empty((nv, 4 + nb))
    k[:, :4], c[:, :4] = a[:, 0:4], a[:, 4:8]
    m = a[:, _MASS_COLUMNS[:2] + [15] * nb + _MASS_COLUMNS[2:]] if nb else a[:, _MASS_COLUMNS]
    if nb:
        carbody = vehicles[0].carbody
        if isinstance(carbody, BeamCarbody):  # eq. (5): m_mn = rho_c ∫X², k_mn = EI ∫X''²
            beam = beam_modes(vehicles[0].L, nb)
            mm = (a[:, 8] / a[:, 14])[:, None] * np.asarray(beam.modal_mass, float)
            km = a[:, 12, None] * np.asarray(beam.modal_curvature, float)
            zeta = a[:, 13, None]  # zeta_s, the same for every mode
        else:
            modes = carbody.modes[:nb]
            mm = np.tile([mode.mass for mode in modes], (nv, 1)).astype(float)
            km = mm * (2 * np.pi * np.array([mode.f_hz for mode in modes])) ** 2
            zeta = np.tile([mode.zeta for mode in modes], (nv, 1))
        m[:, 2 : 2 + nb], k[:, 4:] = mm, km  # (column 15 was a placeholder)
        c[:, 4:] = 2 * zeta * np.sqrt(km * mm)
    if vehicles and vehicles[0].equipment:  # one geometry: the same number of items
        e = np.array([[(i.mass, i.omega, i.zeta) for i in v.equipment] for v in vehicles])
        me, we, ze = e[..., 0], e[..., 1], e[..., 2]
        k = np.concatenate([k, me * we**2], axis=1)
        c = np.concatenate([c, 2 * ze * me * we], axis=1)
        m = np.concatenate([m, me], axis=1)
    return k, c, m
