"""Carbody geometry: the named points and the deflection rows of eq. (1) at any position.

Positions are public as ``x``, measured from the **front** end of the carbody;
the beam coordinate of eq. (1) is ``xi = L - x`` from the rear end and
``s = L/2 - x`` is the distance ahead of the centre (see :mod:`railss.model.eom`).

The flexible part of the deflection comes from the vehicle's ``carbody``
(:mod:`railss.vehicle.modaldata`): the uniform beam's eigenfunctions X_n of eq. (2),
or the mode shapes of modal data, interpolated between their samples by a
cubic Hermite spline when the slopes are given and by a not-a-knot cubic
spline of the shape when they are not.
"""

from __future__ import annotations

import math
import os

import numpy as np

from ..errors import InputError
from ..io.output import write_atomic
from ..realvalue import as_real
from .beam import beam_modes
from .modaldata import BeamCarbody, ModalCarbody
from .params import Vehicle

__all__ = [
    "POINT_NAMES",
    "carbody_labels",
    "carbody_points",
    "carbody_shape",
    "carbody_symmetries",
    "mode_shapes",
    "profile_grid",
    "write_modal_file",
]

POINT_NAMES = ("front", "centre", "rear")
"""The named carbody points: above bogie 1, at the centre, above bogie 2."""

_SYMMETRY_TOL = 1e-3
"""Largest mirror mismatch, relative to the shape's peak, of an inferred symmetry."""


def _interpolants(carbody: ModalCarbody) -> tuple:
    """The splines of the modes' shapes, made once per carbody and kept on it."""
    cached = carbody.__dict__.get("_splines")
    if cached is None:
        from scipy.interpolate import CubicHermiteSpline, CubicSpline

        cached = tuple(
            CubicSpline(m.x, m.shape)
            if m.slope is None
            else CubicHermiteSpline(m.x, m.shape, m.slope)
            for m in carbody.modes
        )
        carbody.__dict__["_splines"] = cached  # not a field: equality and hash ignore it
    return cached


def mode_shapes(carbody, L: float, x, n_bending: int, upto: int = 0) -> np.ndarray:
    """The flexible mode shapes phi_n(x) and their derivatives d/dx (x from the front).

    Parameters
    ----------
    carbody : BeamCarbody or ModalCarbody
        The vehicle's carbody description.
    L : float
        Carbody length, m.
    x : array_like
        Positions from the front end, m.
    n_bending : int
        Number of flexible modes (the first ones).
    upto : {0, 1, 2, 3}
        Highest order of the derivative d/dx.

    Returns
    -------
    ndarray, shape ``(upto + 1, n_bending, len(x))``
        For the beam ``phi_n(x) = X_n(L - x)`` (eq. 2), so that
        ``d/dx = (-1)^d X_n^(d)``.

    Raises
    ------
    InputError
        A position outside the samples of modal data (named ``x``).
    """
    x = np.atleast_1d(np.asarray(x, dtype=float))
    if isinstance(carbody, BeamCarbody):
        X = beam_modes(L, n_bending).shapes(L - x, upto)
        return X * np.array([1.0, -1.0, 1.0, -1.0][: upto + 1])[:, None, None]
    out = np.empty((upto + 1, n_bending, len(x)))
    for k, (mode, spline) in enumerate(
        zip(carbody.modes[:n_bending], _interpolants(carbody), strict=False)
    ):
        tol = 1e-9 * max(1.0, abs(mode.x[-1]))
        outside = (x < mode.x[0] - tol) | (x > mode.x[-1] + tol)
        if np.any(outside):
            raise InputError(
                "x",
                float(x[outside][0]),
                f"lies outside the samples of {carbody.name} mode {k + 1} "
                f"({mode.x[0]:g} to {mode.x[-1]:g} m from the front end)",
            )
        xc = np.clip(x, mode.x[0], mode.x[-1])
        for d in range(upto + 1):
            out[d, k] = spline(xc, d)
    return out


def profile_grid(vehicle: Vehicle, n_points: int) -> np.ndarray:
    """The positions of a profile along the carbody: the whole carbody, or the modal samples.

    Parameters
    ----------
    vehicle : Vehicle
    n_points : int
        Grid size, >= 2.

    Returns
    -------
    ndarray
        ``n_points`` equally spaced positions from 0 to L (m from the front
        end); for modal data only over the positions every mode has samples
        for (:meth:`railss.vehicle.modaldata.ModalCarbody.span`), within 0..L:
        a file sampled over 3-23 m gives the profile over 3-23 m.
    """
    lo, hi = 0.0, vehicle.L
    if isinstance(vehicle.carbody, ModalCarbody):
        a, b = vehicle.carbody.span()
        lo, hi = max(lo, a), min(hi, b)
    return np.linspace(lo, hi, n_points)


def carbody_shape(
    vehicle: Vehicle, x, n_bending: int | None = None, derivative: int = 0
) -> np.ndarray:
    """Rows mapping carbody coordinates to deflection (or slope) at positions x.

    Implements eq. (1) with ``x`` measured from the front end:
    ``w(x) = z_c + (L/2 - x) theta_c + sum_n X_n(L - x) T_n`` (the pitch term
    of eq. (30)), with the vehicle's flexible modes in place of X_n.  With
    ``derivative=1`` it returns the nose-up slope ``dw/ds`` with
    ``s = L/2 - x``.

    Parameters
    ----------
    vehicle : Vehicle
        Its ``carbody`` gives the flexible modes.
    x : array_like
        Positions from the front end, m, in [0, L].
    n_bending : int, optional
        Number of flexible modes (0 for the rigid carbody); all the carbody's
        by default.
    derivative : {0, 1}
        0 for the deflection, 1 for the nose-up slope.

    Returns
    -------
    ndarray, shape (len(x), 2 + n_bending)
    """
    x = np.atleast_1d(np.asarray(x, dtype=float))
    n = vehicle.carbody.count(n_bending)
    if derivative == 0:
        rigid = [np.ones_like(x), vehicle.L / 2 - x]
    elif derivative == 1:
        rigid = [np.zeros_like(x), np.ones_like(x)]
    else:
        raise ValueError(f"derivative = {derivative!r}: must be 0 or 1")
    rows = np.column_stack(rigid)
    if not n:
        return rows
    if isinstance(vehicle.carbody, BeamCarbody):  # kept per (L, n) for the pivots
        modes = beam_modes(vehicle.L, n).shape(vehicle.L - x, derivative)
    else:  # d/ds = -d/dx
        modes = (-1) ** derivative * mode_shapes(vehicle.carbody, vehicle.L, x, n, derivative)[-1]
    return np.column_stack([rows, modes.T])


def carbody_labels(vehicle: Vehicle, n_bending: int | None = None) -> tuple[str, ...]:
    """Names of the flexible modes, as in the modal tables.

    Parameters
    ----------
    vehicle : Vehicle
    n_bending : int, optional
        Number of flexible modes; all by default.

    Returns
    -------
    tuple of str
        ``first bending``, ``second bending``, ``bending 3``, ... for the
        beam; the file's labels for modal data.
    """
    n = vehicle.carbody.count(n_bending)
    if isinstance(vehicle.carbody, ModalCarbody):
        return tuple(m.label for m in vehicle.carbody.modes[:n])
    named = ("first bending", "second bending")
    return tuple(named[k] if k < 2 else f"bending {k + 1}" for k in range(n))


def carbody_symmetries(vehicle: Vehicle, n_bending: int | None = None) -> tuple[str, ...]:
    """Symmetry of each flexible mode about the carbody centre.

    The beam's modes alternate, symmetric first (eq. 2).  Modal data keep
    the file's ``symmetry``; without one, the shape is compared with its
    mirror image ``phi(L - x)`` over the samples whose mirror lies within
    them: ``symmetric`` (or ``antisymmetric``) when ``phi(x) - phi(L - x)``
    (or ``phi(x) + phi(L - x)``) stays within 0.1 % of the shape's peak,
    ``asymmetric`` otherwise.

    Parameters
    ----------
    vehicle : Vehicle
    n_bending : int, optional
        Number of flexible modes; all by default.

    Returns
    -------
    tuple of str
        Each ``symmetric``, ``antisymmetric`` or ``asymmetric``.
    """
    n = vehicle.carbody.count(n_bending)
    if isinstance(vehicle.carbody, BeamCarbody):
        return tuple("symmetric" if k % 2 == 0 else "antisymmetric" for k in range(n))
    out = []
    for k, mode in enumerate(vehicle.carbody.modes[:n]):
        if mode.symmetry is not None:
            out.append(mode.symmetry)
            continue
        x = np.asarray(mode.x)
        x = x[(vehicle.L - x >= mode.x[0]) & (vehicle.L - x <= mode.x[-1])]
        phi = mode_shapes(vehicle.carbody, vehicle.L, x, k + 1)[0, k]
        mirror = mode_shapes(vehicle.carbody, vehicle.L, vehicle.L - x, k + 1)[0, k]
        peak = np.max(np.abs(phi)) if len(x) else 0.0
        if peak and np.max(np.abs(phi - mirror)) <= _SYMMETRY_TOL * peak:
            out.append("symmetric")
        elif peak and np.max(np.abs(phi + mirror)) <= _SYMMETRY_TOL * peak:
            out.append("antisymmetric")
        else:
            out.append("asymmetric")
    return tuple(out)


def _toml_list(values) -> str:
    items = [repr(float(v) + 0.0) for v in values]
    lines = [", ".join(items[i : i + 4]) for i in range(0, len(items), 4)]
    return "[\n    " + ",\n    ".join(lines) + ",\n]"


MAX_POINTS = 100_000
"""The largest grid of :func:`write_modal_file` (a file of a few MB per mode)."""


def write_modal_file(
    vehicle: Vehicle, path: str | os.PathLike, n_bending: int | None = None, *, points: int = 201
) -> None:
    """Write the vehicle's uniform-beam bending modes as a modal file.

    The shapes ``phi_n(x) = X_n(L - x)`` and slopes ``d phi_n / dx`` are
    sampled on ``points`` equally spaced positions from 0 to L, with the
    pivots and the centre among them (each replaces its nearest grid
    point), together with the modal masses and frequencies of eq. (5) and
    the damping ratio ``zeta_s``.  Read back with
    :func:`railss.vehicle.modaldata.read_modal_file`, the file gives the beam's
    model again (``tests/test_modaldata.py`` checks it to 1e-6).

    Parameters
    ----------
    vehicle : Vehicle
        A vehicle with the beam carbody (the default).
    path : str or os.PathLike
        The TOML file, written whole or not at all
        (:func:`railss.io.output.write_atomic`).
    n_bending : int, optional
        Number of bending modes; the carbody's own number by default.
    points : int
        Grid size, 4 to :data:`MAX_POINTS`.

    Raises
    ------
    InputError
        The vehicle's carbody is modal data already, or ``points`` is out of range.
    """
    if not isinstance(vehicle, Vehicle):
        raise InputError("vehicle", vehicle, "must be a railss.Vehicle")
    if not isinstance(vehicle.carbody, BeamCarbody):
        raise InputError(
            "vehicle", "modal carbody", "must have the beam carbody to write its modes"
        )
    n = vehicle.carbody.count(n_bending)
    if isinstance(points, bool) or not isinstance(points, int) or not 4 <= points <= MAX_POINTS:
        raise InputError("points", points, f"must be a whole number from 4 to {MAX_POINTS}")
    L = vehicle.L
    x = np.linspace(0.0, L, points)
    for xp in (L / 2 - vehicle.a_c, L / 2, L / 2 + vehicle.a_c):
        x[np.argmin(np.abs(x - xp))] = xp
    x = np.unique(x)
    phi = mode_shapes(vehicle.carbody, L, x, n, upto=1)
    labels = carbody_labels(vehicle, n)
    sym = carbody_symmetries(vehicle, n)
    lines = [
        "# Carbody modal data for railss (--modes): the uniform beam's bending modes",
        f"# L = {L!r} m, EI = {vehicle.EI!r} N m^2, m_c = {vehicle.m_c!r} kg; x from the front end",
        f"x = {_toml_list(x)}",
    ]
    for k, (m, f) in enumerate(
        zip(vehicle.modal_mass(n), vehicle.bending_frequencies(n), strict=True)
    ):
        lines += [
            "",
            "[[mode]]",
            f'label = "{labels[k]}"',
            f'symmetry = "{sym[k]}"',
            f"f_hz = {f!r}",
            f"zeta = {vehicle.zeta_s!r}",
            f"modal_mass = {m!r}",
            f"shape = {_toml_list(phi[0, k])}",
            f"slope = {_toml_list(phi[1, k])}",
        ]
    write_atomic(path, "\n".join(lines) + "\n")


def carbody_points(vehicle: Vehicle, at=None, x=None) -> list[tuple[str, float]]:
    """Resolve named points and positions to ``(label, x_m)`` pairs.

    Parameters
    ----------
    vehicle : Vehicle
    at : iterable of str, optional
        Named points: ``front`` (above bogie 1, ``L/2 - a_c``), ``centre``
        (``L/2``) and ``rear`` (above bogie 2, ``L/2 + a_c``).
    x : iterable of float, optional
        Positions from the front end, m, each in [0, L]; labelled ``x=<value>``.

    Returns
    -------
    list of (str, float)
        All three named points when neither ``at`` nor ``x`` is given.
    """
    if at is None and x is None:
        at = POINT_NAMES
    named = {
        "front": vehicle.L / 2 - vehicle.a_c,
        "centre": vehicle.L / 2,
        "rear": vehicle.L / 2 + vehicle.a_c,
    }
    out = []
    if at is not None and not isinstance(at, str | list | tuple):
        raise InputError("at", at, "must be a point name or a list of them")
    for name in [] if at is None else ([at] if isinstance(at, str) else at):
        if not isinstance(name, str) or name not in named:
            raise InputError("point", name, f"must be one of {', '.join(POINT_NAMES)}")
        out.append((name, round(named[name], 12)))  # 3.7, not 3.6999999999999993
    try:
        xs = [] if x is None else np.atleast_1d(x).tolist()
    except ValueError:  # a ragged nesting: each item judged below
        xs = np.atleast_1d(np.asarray(x, dtype=object)).tolist()
    for value in xs:
        try:
            metres = as_real(value)  # int, float, Fraction, Decimal, numpy scalars
        except TypeError:
            raise InputError("x", value, "must be a number of metres") from None
        if not (math.isfinite(metres) and 0 <= metres <= vehicle.L):
            raise InputError("x", value, f"must satisfy 0 <= x <= L = {vehicle.L:g} m")
        value = metres + 0.0  # no -0.0
        out.append((f"x={value:g}", value))
    if not out:
        raise InputError("points", [], "must name at least one point (--at) or position (--x)")
    return out
