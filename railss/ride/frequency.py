r"""Frequency responses of the carbody: python-control FRDs with the wheelbase filtering.

Carbody acceleration per unit track irregularity
------------------------------------------------
The four axles meet one vertical irregularity ``eta`` at the time offsets
``tau_j = s_j / V`` of eq. (6) (``s_j`` is the axle's distance ahead of the
carbody centre, :func:`railss.covariance.spectral.axle_offsets`), so that
``eta_j(t) = eta(t + tau_j)``.  With ``H_j(iω)`` the carbody acceleration at a
point per unit displacement under axle j alone, the response to the
irregularity (referred to the carbody centre) is the exact wheelbase-filtered
sum

.. math::  H(x, iω) = \sum_{j=1}^{4} H_j(x, iω)\, e^{iω\tau_j},

which is ``-ω² H̄_c(x, ω)`` of eqs. (29)-(31).  Written with the excitation
modes of eqs. (17)-(18) the same sum reads
``H = Σ_k H_k^±(iω) F_k(ω)`` with the geometric (wheelbase) filters

========================  ===================================================
excitation mode           wheelbase factor F_k (``u = ω a_c / V``, ``b = ω a_b / V``)
========================  ===================================================
``eta1_plus``  (17)       ``cos u cos b``
``eta2_plus``  (17)       ``-sin u sin b``
``eta1_minus`` (18)       ``i sin u cos b``
``eta2_minus`` (18)       ``i cos u sin b``
========================  ===================================================

and ``H_k^±`` the response to a unit excitation mode (``eta = U eta^±``,
:func:`railss.model.eom.pm_transform`).  At the carbody centre only the symmetric
modes act, filtered by ``cos u``: this is the strong filtering that the paper
points out at the centre; above the bogies the antisymmetric modes add in with
``sin u``, so no frequency is filtered out completely.

All responses are returned as python-control
:class:`~control.FrequencyResponseData` objects with named signals (inputs
``eta`` or ``eta1..eta4`` or ``eta1_plus..eta2_minus``; outputs
``acc_<point>``), so ``ct.bode_plot(resp)`` and ``resp.plot()`` work and they
combine with other systems: ``axle_response(v) * track_inputs(v, 250)`` is
``acceleration_response(v, 250)``.

The weighted spectrum and the band breakdown of the comfort index are in
:mod:`railss.ride.spectrum`.
"""

from __future__ import annotations

import control as ct
import numpy as np

from ..covariance.spectral import SpectralModel, spectral_of
from ..errors import InputError
from ..model.eom import carbody_points
from ..model.pm import pm_transform
from ..model.prepared import prepare
from ..model.statespace import point_signal
from ..standards.weighting import check_standard, wab_response
from ..track.excitation import axle_offsets, temporal_density
from ..track.spectra import check_speed
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle

__all__ = [
    "EXCITATION_MODES",
    "acceleration_response",
    "axle_response",
    "default_frequencies",
    "excitation_response",
    "track_inputs",
    "track_spectrum",
    "weighting_response",
    "wheelbase_factors",
]

EXCITATION_MODES = ("eta1_plus", "eta2_plus", "eta1_minus", "eta2_minus")
"""Names of the excitation modes of eqs. (17)-(18), in that order."""


# ---------------------------------------------------------------- inputs
def default_frequencies(f_min: float = 0.1, f_max: float = 100.0, n: int = 3000) -> np.ndarray:
    """A logarithmic frequency grid, Hz (the default of every response here).

    Parameters
    ----------
    f_min, f_max : float
        First and last frequency, Hz.
    n : int
        Number of frequencies.

    Returns
    -------
    ndarray
    """
    return np.geomspace(f_min, f_max, n)


MAX_FREQUENCY_HZ = 1e6
"""The highest frequency of a response, Hz (far above the model's modes; (2πf)² stays finite)."""


def _frequencies(f_hz) -> np.ndarray:
    if f_hz is None:
        return default_frequencies()
    try:
        f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    except (TypeError, ValueError, OverflowError):
        f = np.empty((0, 0))  # refused below
    if f.ndim != 1 or f.size == 0:
        raise InputError("f_hz", f_hz, "must be a non-empty 1-D sequence of frequencies in Hz")
    if not np.all(np.isfinite(f)) or np.any(f <= 0) or np.any(f > MAX_FREQUENCY_HZ):
        rule = f"must hold frequencies from 0 (excluded) to {MAX_FREQUENCY_HZ:g} Hz"
        raise InputError("f_hz", f_hz, rule)
    if np.any(np.diff(f) <= 0):
        raise InputError("f_hz", f_hz, "must be strictly increasing")
    return f


def _spectral(vehicle: Vehicle, model: str, standard: str = "en12299") -> SpectralModel:
    """The spectral model of a checked vehicle, kept on its prepared model."""
    return spectral_of(prepare(vehicle, model), standard)


def _points(vehicle: Vehicle, model: str, at, x) -> tuple[list[tuple[str, float]], np.ndarray]:
    points = carbody_points(vehicle, at, x)
    phi = prepare(vehicle, model).shapes([p[1] for p in points])
    return points, phi


def _outputs(points) -> list[str]:
    return [f"acc_{point_signal(label)}" for label, _ in points]


def _speed(speed_kmh) -> float:
    return check_speed(speed_kmh) / 3.6


# ---------------------------------------------------------------- numeric core
def axle_accelerations(
    vehicle: Vehicle, model: str, omega: np.ndarray, phi: np.ndarray
) -> np.ndarray:
    """Carbody accelerations per unit displacement under each axle (no delays).

    Parameters
    ----------
    vehicle : Vehicle
    model : {'flexible', 'rigid'}
    omega : ndarray
        Angular frequencies, rad/s.
    phi : ndarray, shape (npts, nc)
        Rows of :func:`railss.model.eom.carbody_shape` at the points.

    Returns
    -------
    ndarray, complex, shape (len(omega), npts, 4)
        ``H_j(x, iω)`` from :meth:`railss.covariance.spectral.SpectralModel.H`.
    """
    H = _spectral(vehicle, model).H(1j * np.asarray(omega, dtype=float))
    return np.einsum("njc,pc->npj", H, phi)


def delay_factors(vehicle: Vehicle, V: float, omega: np.ndarray) -> np.ndarray:
    """``exp(i ω tau_j)`` of eq. (6), shape (len(omega), 4); V in m/s."""
    tau = axle_offsets(vehicle) / V
    return np.exp(1j * np.asarray(omega, dtype=float)[:, None] * tau[None, :])


def wheelbase_factor_values(vehicle: Vehicle, V: float, omega: np.ndarray) -> np.ndarray:
    """The geometric filters F_k of the excitation modes (eqs. 17-18), shape (N, 4).

    ``cos u cos b, -sin u sin b, i sin u cos b, i cos u sin b`` with
    ``u = ω a_c / V`` and ``b = ω a_b / V`` (see the module docstring).
    """
    u = np.asarray(omega, dtype=float) * vehicle.a_c / V
    b = np.asarray(omega, dtype=float) * vehicle.a_b / V
    return np.column_stack(
        [
            np.cos(u) * np.cos(b),
            -np.sin(u) * np.sin(b),
            1j * np.sin(u) * np.cos(b),
            1j * np.cos(u) * np.sin(b),
        ]
    ).astype(complex)


def filtered_accelerations(
    vehicle: Vehicle, model: str, V: float, omega: np.ndarray, phi: np.ndarray
) -> np.ndarray:
    """``Σ_j H_j(x, iω) e^{iω tau_j}``: shape (len(omega), npts); V in m/s."""
    Hj = axle_accelerations(vehicle, model, omega, phi)
    return np.einsum("npj,nj->np", Hj, delay_factors(vehicle, V, omega))


# ---------------------------------------------------------------- FRD objects
def _frd(data: np.ndarray, f_hz: np.ndarray, inputs, outputs, name: str):
    return ct.frd(data, 2 * np.pi * f_hz, inputs=list(inputs), outputs=list(outputs), name=name)


def acceleration_response(
    vehicle: Vehicle | None = None,
    speed_kmh: float = 250.0,
    *,
    model: str = "flexible",
    at=None,
    x=None,
    f_hz=None,
) -> ct.FrequencyResponseData:
    """Carbody acceleration per unit irregularity, with the four axles' delays.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speed_kmh : float
        Speed, km/h; it sets the axle delays ``tau_j`` of eq. (6).
    model : {'flexible', 'rigid'}
    at, x
        Named points and/or positions from the front end, m
        (:func:`railss.model.eom.carbody_points`); all three named points by default.
    f_hz : array_like, optional
        Frequencies, Hz, strictly increasing (default :func:`default_frequencies`).

    Returns
    -------
    control.FrequencyResponseData
        Input ``eta`` (the irregularity under the carbody centre, m); outputs
        ``acc_<point>`` (m/s²).  Its value is ``Σ_j H_j e^{iω tau_j}``
        (module docstring), i.e. ``-ω² H̄_c(x, ω)`` of eq. (30).
    """
    vehicle = as_vehicle(vehicle)
    V = _speed(speed_kmh)
    f = _frequencies(f_hz)
    points, phi = _points(vehicle, model, at, x)
    data = filtered_accelerations(vehicle, model, V, 2 * np.pi * f, phi)
    return _frd(
        data.T[:, None, :], f, ["eta"], _outputs(points),
        f"railss_{model}_{V * 3.6:g}kmh".replace(".", "p"),  # no '.' in a system name
    )  # fmt: skip


def axle_response(
    vehicle: Vehicle | None = None,
    *,
    model: str = "flexible",
    at=None,
    x=None,
    axle: int | None = None,
    f_hz=None,
) -> ct.FrequencyResponseData:
    """Carbody acceleration per unit displacement under single axles (no filtering).

    Parameters
    ----------
    vehicle : Vehicle, optional
    model : {'flexible', 'rigid'}
    at, x
        Points, as for :func:`acceleration_response`.
    axle : {1, 2, 3, 4}, optional
        One axle (1 leads); all four inputs by default.
    f_hz : array_like, optional

    Returns
    -------
    control.FrequencyResponseData
        Inputs ``eta1..eta4`` (or ``eta<axle>``), m; outputs ``acc_<point>``,
        m/s².  Independent of the speed: the wheelbase filtering is in
        :func:`track_inputs`.
    """
    vehicle = as_vehicle(vehicle)
    f = _frequencies(f_hz)
    points, phi = _points(vehicle, model, at, x)
    data = np.transpose(axle_accelerations(vehicle, model, 2 * np.pi * f, phi), (1, 2, 0))
    inputs = [f"eta{j}" for j in range(1, 5)]
    if axle is not None:
        if isinstance(axle, bool) or axle not in (1, 2, 3, 4):
            raise InputError("axle", axle, "must be 1, 2, 3 or 4 (axle 1 leads)")
        data, inputs = data[:, axle - 1 : axle, :], [inputs[axle - 1]]
    return _frd(data, f, inputs, _outputs(points), f"railss_{model}_axles")


def excitation_response(
    vehicle: Vehicle | None = None,
    *,
    model: str = "flexible",
    at=None,
    x=None,
    f_hz=None,
) -> ct.FrequencyResponseData:
    """Carbody acceleration per unit excitation mode of eqs. (17)-(18) (no filtering).

    Inputs :data:`EXCITATION_MODES`; a unit ``eta1_plus`` lifts all four axles
    together, ``eta2_plus`` pitches the two bogies in opposite senses,
    ``eta1_minus`` lifts bogie 1 and lowers bogie 2, ``eta2_minus`` pitches both
    bogies alike.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    model : {'flexible', 'rigid'}
    at, x
        Points, as for :func:`acceleration_response`.
    f_hz : array_like, optional
        Frequencies, Hz (default :func:`default_frequencies`).

    Returns
    -------
    control.FrequencyResponseData
        Inputs :data:`EXCITATION_MODES`, outputs ``acc_<point>``.
    """
    vehicle = as_vehicle(vehicle)
    f = _frequencies(f_hz)
    points, phi = _points(vehicle, model, at, x)
    _, _, U = pm_transform()
    Hj = axle_accelerations(vehicle, model, 2 * np.pi * f, phi)
    data = np.transpose(Hj @ U, (1, 2, 0))
    return _frd(data, f, EXCITATION_MODES, _outputs(points), f"railss_{model}_modes")


def track_inputs(
    vehicle: Vehicle | None = None,
    speed_kmh: float = 250.0,
    *,
    f_hz=None,
    basis: str = "axles",
) -> ct.FrequencyResponseData:
    """From the irregularity under the carbody centre to the axle inputs.

    Parameters
    ----------
    vehicle : Vehicle, optional
    speed_kmh : float
    f_hz : array_like, optional
    basis : {'axles', 'modes'}
        ``axles``: outputs ``eta1..eta4`` with values ``exp(i ω tau_j)`` (the
        delays of eq. 6); ``modes``: outputs :data:`EXCITATION_MODES` with the
        wheelbase factors of :func:`wheelbase_factors`.

    Returns
    -------
    control.FrequencyResponseData
        Input ``eta``.
    """
    vehicle = as_vehicle(vehicle)
    V = _speed(speed_kmh)
    f = _frequencies(f_hz)
    omega = 2 * np.pi * f
    if basis == "axles":
        data, outputs = delay_factors(vehicle, V, omega), [f"eta{j}" for j in range(1, 5)]
    elif basis == "modes":
        data, outputs = wheelbase_factor_values(vehicle, V, omega), EXCITATION_MODES
    else:
        raise InputError("basis", basis, "must be 'axles' or 'modes'")
    return _frd(data.T[:, None, :], f, ["eta"], outputs, f"track_{basis}_{speed_kmh:g}kmh")


def wheelbase_factors(
    vehicle: Vehicle | None = None, speed_kmh: float = 250.0, f_hz=None
) -> dict[str, np.ndarray]:
    """The geometric (wheelbase) filters of the excitation modes, by name.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speed_kmh : float
    f_hz : array_like, optional
        Frequencies, Hz (default :func:`default_frequencies`).

    Returns
    -------
    dict of str to ndarray (complex)
        ``{"eta1_plus": cos u cos b, "eta2_plus": -sin u sin b,
        "eta1_minus": i sin u cos b, "eta2_minus": i cos u sin b}`` with
        ``u = ω a_c / V`` and ``b = ω a_b / V``.
    """
    vehicle = as_vehicle(vehicle)
    F = wheelbase_factor_values(vehicle, _speed(speed_kmh), 2 * np.pi * _frequencies(f_hz))
    return dict(zip(EXCITATION_MODES, F.T, strict=True))


def weighting_response(f_hz=None, standard: str = "en12299") -> ct.FrequencyResponseData:
    """Wa·Wb of eqs. (27)-(28) as an FRD: input ``acc``, output ``acc_w``.

    Parameters
    ----------
    f_hz : array_like, optional
        Frequencies, Hz (default :func:`default_frequencies`).
    standard : {'en12299', 'iso2631'}
        ``iso2631`` gives the ISO variant (see :mod:`railss.standards.weighting`).

    Returns
    -------
    control.FrequencyResponseData
        ``abs(resp.frdata[0, 0])`` is ``|Wa·Wb|``.
    """
    standard = check_standard(standard)
    f = _frequencies(f_hz)
    data = wab_response(2j * np.pi * f, standard)[None, None, :]
    return _frd(data, f, ["acc"], ["acc_w"], f"Wab_{standard}")


def track_spectrum(f_hz, speed_kmh: float = 250.0, track="poor") -> np.ndarray:
    """G(ω) of eq. (25) at ω = 2πf: two-sided, m²/(rad/s), σ_η² = (1/π)∫_0^∞ G dω.

    Parameters
    ----------
    f_hz : array_like
        Frequencies, Hz.
    speed_kmh : float
    track : str, float or TrackSpectrum
        A track of :func:`railss.track.spectra.track_spectrum` (a name, the A of
        eq. (23), rad·m, or a spectrum); zero outside its band.

    Returns
    -------
    ndarray
    """
    omega = 2 * np.pi * _frequencies(f_hz)
    return temporal_density(track, omega, _speed(speed_kmh))
