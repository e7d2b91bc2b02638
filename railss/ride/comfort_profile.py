"""N_MV and the other indices along the whole carbody, and its maximum.

:func:`railss.comfort_profile` and the profile maximum of each covariance.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable

import numpy as np

from ..active.closedloop import closed_loop_of
from ..active.loopbatch import loop_covariance_batch
from ..active.schedule import controller_at
from ..covariance.profile import variance_max
from ..errors import InputError
from ..model.prepared import PreparedModel, prepare
from ..realvalue import as_real
from ..standards.indices import INDICES
from ..standards.weighting import check_standard
from ..track.spectra import check_speed
from ..vehicle.argument import as_vehicle
from ..vehicle.carbody import profile_grid
from ..vehicle.params import Vehicle
from .comfort_index import (
    PHI_95,
    _check_method,
    _resolve_indices,
    _weightings,
    covariance_of,
    n_mv,
)
from .comfort_result import _data_frame as _data_frame  # railss.studies.result uses it
from .profile_result import IndexProfile, ProfileResult

__all__ = ["comfort_profile", "profile_from_covariance", "profile_max", "profile_max_of"]


def profile_max(
    vehicle: Vehicle, model: str, Sigma: np.ndarray, *, n_points: int = 265
) -> tuple[np.ndarray, np.ndarray]:
    """Location and value of the maximum of N_MV(x) along the carbody, per Σ.

    Parameters
    ----------
    vehicle : Vehicle
    model : {'flexible', 'rigid'}
        The model that Σ belongs to.
    Sigma : ndarray, shape (nc, nc) or (n, nc, nc)
        Covariances of the weighted carbody-coordinate accelerations, e.g. from
        :func:`railss.covariance.batched.covariance_batch` at n speeds.
    n_points : int
        Grid points on [0, L] from which the maximum is refined.

    Returns
    -------
    x_max : ndarray, shape (n,)
        Distance of the maximum from the front end, m.
    N_max : ndarray, shape (n,)
        The maximum of N_MV(x) (eq. 29).
    """
    return profile_max_of(prepare(as_vehicle(vehicle), model), Sigma, n_points=n_points)


def profile_max_of(
    pm: PreparedModel, Sigma: np.ndarray, *, n_points: int = 265
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`profile_max` of a prepared model.

    Parameters
    ----------
    pm : PreparedModel
        The vehicle and model that Σ belongs to.
    Sigma, n_points
        As for :func:`profile_max`.

    Returns
    -------
    x_max, N_max : ndarray, shape (n,)
    """
    n_points = _check_n_points(n_points)
    S = np.asarray(Sigma, dtype=float)
    S = S[None] if S.ndim == 2 else S
    x = profile_grid(pm.vehicle, n_points)
    _, x_max, f_max = variance_max(pm, S, x)
    return x_max, n_mv(f_max)


def profile_from_covariance(
    vehicle: Vehicle, S: np.ndarray, n_bending: int, x: np.ndarray
) -> tuple[np.ndarray, float, float]:
    """N_MV(x) from a carbody covariance, and the located maximum (x_max, N_max).

    The variance is a quadratic form in the mode shapes, evaluated on the grid
    ``x`` and refined off it by Newton's method on its derivative (see
    :func:`profile_max`).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle whose mode shapes (eq. 2) map Σ to positions.
    S : ndarray, shape (nc, nc)
        Covariance of the carbody coordinates
        (:func:`~railss.ride.comfort_index.carbody_covariance`).
    n_bending : int
        Bending modes in ``S`` (0 for the rigid carbody).
    x : ndarray
        Grid of positions from the front end, m, increasing.

    Returns
    -------
    N_MV : ndarray
        N_MV (eq. 29) on the grid.
    x_max : float
        Position of the maximum, m (refined off the grid).
    N_max : float
        The maximum of N_MV(x).
    """
    pm = PreparedModel(as_vehicle(vehicle), "rigid" if n_bending == 0 else "flexible", n_bending)
    return _profile(pm, S, x)


def _profile(pm: PreparedModel, S: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, float, float]:
    """:func:`profile_from_covariance` of a prepared model."""
    x = np.asarray(x, dtype=float)
    grid, x_max, f_max = variance_max(pm, np.asarray(S)[None], x)
    return n_mv(grid[0]), float(x_max[0]), float(n_mv(f_max[0]))


def _check_n_points(n_points) -> int:
    if (
        isinstance(n_points, bool)
        or not isinstance(n_points, numbers.Real)
        or not math.isfinite(as_real(n_points))
        or int(n_points) != n_points
        or not 3 <= n_points <= 1_000_000
    ):
        raise InputError("n_points", n_points, "must be a whole number from 3 to 1000000")
    return int(n_points)


def comfort_profile(
    vehicle: Vehicle | None = None,
    speed_kmh: float = 250.0,
    *,
    model: str = "flexible",
    n_points: int = 265,
    track="poor",
    method: str = "covariance",
    standard: str = "en12299",
    index: str | Iterable[str] = "nmv",
    duration: float | None = None,
    controller=None,
    actuator=None,
) -> ProfileResult:
    """N_MV(x) along the whole carbody, and its maximum (the true critical point).

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speed_kmh : float
        Running speed, km/h.
    model : {'flexible', 'rigid'}
        Carbody model.
    n_points : int
        Grid points on [0, L] (the maximum is refined off the grid).
    track, method, standard, controller, actuator
        As for :func:`~railss.ride.comfort_index.comfort` (a schedule gives its
        controller at ``speed_kmh``).
    index : str or iterable of str
        Comfort indices, as for :func:`~railss.ride.comfort_index.comfort`: each other than ``nmv``
        is
        profiled through its own weighting, with its own maximum
        (``result.indices[name]``, :meth:`ProfileResult.maximum`).
    duration : float, optional
        Run length T, s, of the vibration dose value; giving it adds ``vdv``.

    Returns
    -------
    ProfileResult
        N_MV on the grid and its refined maximum, and the same for each other index.
    """
    vehicle = as_vehicle(vehicle)
    n_points = _check_n_points(n_points)
    standard = check_standard(standard)
    names, duration = _resolve_indices(index, duration)
    x = profile_grid(vehicle, n_points)
    pm = prepare(vehicle, model)
    if controller is not None:
        controller = controller_at(controller, check_speed(speed_kmh), actuator)
    elif actuator is not None:
        raise InputError("actuator", actuator, "needs a controller (the passive vehicle has none)")
    profiles = {}
    for w in _weightings(standard, names):
        if controller is not None:
            cl, V = closed_loop_of(pm, controller, standard=w), check_speed(speed_kmh) / 3.6
            S = loop_covariance_batch(cl, V, track, _check_method(method))[0][0]
        else:
            S = covariance_of(pm, speed_kmh, track, method, w)
        profiles[w] = _profile(pm, S, x)
    N, x_max, N_max = profiles[standard]
    indices = {}
    for name in names:
        if name == "nmv":
            continue
        N_w, x_w, N_w_max = profiles[INDICES[name].weighting]
        # every index is increasing in σ = N_MV / (6 Φ⁻¹(0.95)), so it peaks where σ does
        sigma, sigma_max = N_w / (6 * PHI_95), N_w_max / (6 * PHI_95)
        value = INDICES[name].value
        indices[name] = IndexProfile(
            name, value(sigma, duration), x_w, float(value(sigma_max, duration))
        )
    return ProfileResult(float(speed_kmh), model, x, N, x_max, N_max, indices)
