"""The plausibility rules of modal data: ranges of a mode, and its fit to the vehicle's carbody.

Two kinds of rule, each refusal an :class:`~railss.errors.InputError` naming the
option that gave the modes (``--modes``), the mode and the key (``mode 2: shape``):

* of one mode alone (:func:`check_mode_ranges`): ``f_hz`` within
  :data:`FREQUENCY_RANGE_HZ`, ``zeta`` at most :data:`ZETA_MAX`, the modal
  mass within :data:`MODAL_MASS_RANGE_KG`; neighbouring positions at least
  :data:`MIN_GAP_FRACTION` of the grid's span apart; a given slope at most
  :data:`MAX_SLOPE_FACTOR` times the shape's peak over the span;
* against the vehicle (:func:`check_modal_vehicle`), with the carbody's mass
  taken as spread evenly, ``rho = m_c / L`` (the paper's carbody; a real
  carbody's mass line differs, hence the wide tolerances):

  - the grid lies within the carbody, ``-GRID_TOL L <= x <= (1 + GRID_TOL) L``
    (:data:`GRID_TOL`), and reaches both pivots;
  - each shape is orthogonal to the rigid motions 1 and ``x - L/2``: their
    share of ``∫ rho phi² dx`` over the samples is at most
    :data:`RIGID_SHARE_FULL` when the samples span the carbody (within
    :data:`GRID_TOL` L of each end), at most :data:`RIGID_SHARE_PARTIAL`
    otherwise (a bending mode seen only between the pivots looks much like
    a bounce or pitch there: up to 67 % for the beam of Table 1);
  - its modal mass (``modal_mass``, or 1 kg for a mass-normalised shape) lies
    within a factor :data:`MASS_FACTOR` of ``∫ rho phi² dx`` over the samples
    (times ``L / span`` for a partial grid);
  - no two shapes repeat each other: the absolute cosine of their shapes over the common samples is
    at most :data:`MAX_SHAPE_COSINE`.

These rules are computed in a scaled form, so that no value overflows: a
frequency of 1e200 Hz or a shape entry of 1e300 is refused by its rule, not
by the matrices it would give.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError

__all__ = [
    "FREQUENCY_RANGE_HZ",
    "GRID_TOL",
    "MASS_FACTOR",
    "MAX_FREQUENCY_HZ",
    "MAX_SHAPE_COSINE",
    "MAX_SLOPE_FACTOR",
    "MIN_GAP_FRACTION",
    "MODAL_MASS_RANGE_KG",
    "RIGID_SHARE_FULL",
    "RIGID_SHARE_PARTIAL",
    "ZETA_MAX",
    "check_modal_vehicle",
    "check_mode_ranges",
    "rigid_share",
]

FREQUENCY_RANGE_HZ = (0.4, 1000.0)
"""Natural frequencies of a carbody mode, Hz: from the weightings' lower band edge (below it a
free carbody "mode" is a mechanism) to ten times their upper one (100 Hz)."""

MAX_FREQUENCY_HZ = FREQUENCY_RANGE_HZ[1]
"""Highest natural frequency of a carbody mode, Hz."""

ZETA_MAX = 10.0
"""Largest modal damping ratio: far beyond critical (the equipment mounts' limit too)."""

MODAL_MASS_RANGE_KG = (1e-6, 1e12)
"""Modal masses a mode may have (1 kg for mass-normalised shapes), kg."""

MAX_SHAPE_COSINE = 0.9
"""Largest absolute cosine of two modes' shapes (even mass line): above it one repeats the other."""

MIN_GAP_FRACTION = 1e-6
"""Smallest distance between neighbouring positions, as a fraction of the grid's span."""

MAX_SLOPE_FACTOR = 1e6
"""Largest given ``|slope|`` as a multiple of the shape's peak divided by the grid's span."""

GRID_TOL = 0.02
"""How far (a fraction of L) the grid may reach beyond the carbody's ends, and miss them."""

RIGID_SHARE_FULL = 0.25
"""Largest share of the rigid motions in a shape whose samples span the carbody."""

RIGID_SHARE_PARTIAL = 0.9
"""Largest share of the rigid motions in a shape sampled over part of the carbody."""

MASS_FACTOR = 10.0
"""How far a modal mass may lie from the even-mass estimate ``∫ rho phi² dx`` (either way)."""


def check_mode_ranges(
    name: str, k: int, f_hz: float, x, shape, slope, zeta: float = 0.0, mass: float = 1.0
) -> None:
    """The rules of one mode alone (see the module docstring).

    Parameters
    ----------
    name : str
        The option that gave the modes (``--modes``).
    k : int
        The mode's number, from 1.
    f_hz : float
        Its natural frequency, Hz (> 0, finite).
    x, shape, slope : sequence of float
        Its grid (strictly increasing), shape and slope (or None), finite.
    zeta, mass : float
        Its damping ratio (>= 0) and modal mass, kg (> 0; 1 when mass-normalised).

    Raises
    ------
    InputError
        Named ``name`` with the value ``mode k: <key>``.
    """
    lo, hi = FREQUENCY_RANGE_HZ
    if not lo <= f_hz <= hi:
        rule = f"= {f_hz:g} Hz: must lie within {lo:g} to {hi:g} Hz (a carbody mode)"
        raise InputError(name, f"mode {k}: f_hz", rule)
    if zeta > ZETA_MAX:
        rule = f"= {zeta:g}: must be at most {ZETA_MAX:g} (far beyond critical already)"
        raise InputError(name, f"mode {k}: zeta", rule)
    lo, hi = MODAL_MASS_RANGE_KG
    if not lo <= mass <= hi:
        rule = f"= {mass:g} kg: must lie within {lo:g} to {hi:g} kg"
        raise InputError(name, f"mode {k}: modal_mass", rule)
    xs = np.asarray(x, dtype=float)
    span = xs[-1] / 2 - xs[0] / 2  # halves: no overflow for a grid of ±1e308
    gaps = np.diff(xs / 2)
    i = int(np.argmin(gaps))
    if not gaps[i] >= MIN_GAP_FRACTION * span:
        rule = (
            f"has x = {xs[i]:g} and {xs[i + 1]:g} m only {2 * gaps[i]:.3g} m apart: neighbours "
            f"must be at least {MIN_GAP_FRACTION:g} of the grid's span apart"
        )
        raise InputError(name, f"mode {k}: x", rule)
    if slope is not None:
        peak = float(np.max(np.abs(shape)))
        steep = float(np.max(np.abs(slope)))
        if steep > 0 and math.log10(steep) + math.log10(span) > math.log10(
            MAX_SLOPE_FACTOR * peak / 2
        ):
            rule = (
                f"reaches |slope| = {steep:.3g} 1/m: must be at most {MAX_SLOPE_FACTOR:g} times "
                f"the shape's peak over the grid's span"
            )
            raise InputError(name, f"mode {k}: slope", rule)


def _weights(x: np.ndarray) -> np.ndarray:
    """Trapezoid weights of the samples."""
    w = np.zeros_like(x)
    d = np.diff(x)
    w[:-1] += d / 2
    w[1:] += d / 2
    return w


def rigid_share(x, shape, L: float) -> float:
    """Share of the rigid motions 1 and ``x - L/2`` in ``∫ phi² dx`` over the samples.

    Parameters
    ----------
    x, shape : array_like of float
        The grid, m, and the shape there.
    L : float
        Carbody length, m.

    Returns
    -------
    float
        ``‖P phi‖² / ‖phi‖²`` in the trapezoid inner product (an even mass
        line), P the projection on ``span{1, x - L/2}``: 1 for a rigid
        bounce or pitch, 0 for the uniform beam's bending modes over 0..L.
    """
    x = np.asarray(x, dtype=float)
    phi = np.asarray(shape, dtype=float)
    phi = phi / np.max(np.abs(phi))
    r = np.sqrt(_weights(x))
    B = np.column_stack([np.ones_like(x), (x - L / 2) / L]) * r[:, None]
    Q, _ = np.linalg.qr(B)
    p = Q.T @ (phi * r)
    return float(p @ p / ((phi * r) @ (phi * r)))


def _log_mass(x: np.ndarray, shape: np.ndarray, rho: float, L: float) -> float:
    """log10 of ``rho ∫ phi² dx`` over the samples, scaled to the whole carbody."""
    peak = float(np.max(np.abs(shape)))
    integral = float(_weights(x) @ (shape / peak) ** 2)
    span = float(x[-1] - x[0])
    return math.log10(rho) + 2 * math.log10(peak) + math.log10(integral * L / span)


def check_modal_vehicle(carbody, L: float, m_c: float, pivots: tuple[float, float]) -> None:
    """The rules of modal data against the vehicle's carbody (see the module docstring).

    Parameters
    ----------
    carbody : ModalCarbody
        The modes (each already checked alone).
    L, m_c : float
        Carbody length, m, and mass, kg.
    pivots : tuple of float
        The front and rear pivots, m from the front end.

    Raises
    ------
    InputError
        Named ``carbody.name``, with the value ``mode k: <key>``.
    """
    name, tol, rho = carbody.name, GRID_TOL * L, m_c / L
    for k, mode in enumerate(carbody.modes, start=1):
        x = np.asarray(mode.x, dtype=float)
        if x[0] < -tol or x[-1] > L + tol:
            rule = (
                f"spans {x[0]:g} to {x[-1]:g} m: must lie within the carbody, 0 to L = {L:g} m "
                f"(within {GRID_TOL:.0%} of L; x in m from the front end)"
            )
            raise InputError(name, f"mode {k}: x", rule)
        reach = 1e-9 * max(1.0, abs(pivots[1]))
        if x[0] > pivots[0] + reach or x[-1] < pivots[1] - reach:
            rule = (
                f"spans {x[0]:g} to {x[-1]:g} m: must reach both pivots "
                f"({pivots[0]:g} and {pivots[1]:g} m from the front end)"
            )
            raise InputError(name, f"mode {k}: x", rule)
        shape = np.asarray(mode.shape, dtype=float)
        full = x[0] <= tol and x[-1] >= L - tol
        limit = RIGID_SHARE_FULL if full else RIGID_SHARE_PARTIAL
        share = rigid_share(x, shape, L)
        if share > limit:
            over = "the carbody" if full else f"its samples ({x[0]:g} to {x[-1]:g} m)"
            rule = (
                f"is {share:.0%} rigid bounce and pitch over {over}: a flexible mode must be "
                f"orthogonal to them (at most {limit:.0%}, mass m_c/L spread evenly)"
            )
            raise InputError(name, f"mode {k}: shape", rule)
        implied = _log_mass(x, shape, rho, L)
        given = math.log10(mode.mass)
        if abs(given - implied) > math.log10(MASS_FACTOR):
            key = "modal_mass" if mode.modal_mass is not None else "shape"
            what = (
                f"modal_mass = {mode.mass:.4g} kg"
                if mode.modal_mass is not None
                else "a mass-normalised shape (no modal_mass: 1 kg)"
            )
            estimate = f"{10**implied:.3g}" if abs(implied) < 300 else f"1e{implied:.0f}"
            peak = float(np.max(np.abs(shape)))
            rule = (
                f"gives {what}, but the carbody's mass spread evenly (m_c/L) gives {estimate} kg "
                f"for this shape (peak {peak:.3g}): give the shape's modal mass within a factor "
                f"{MASS_FACTOR:g}"
            )
            raise InputError(name, f"mode {k}: {key}", rule)
    _check_repeats(carbody)


def _check_repeats(carbody) -> None:
    """No shape repeats another: absolute cosine <= MAX_SHAPE_COSINE over the common samples."""
    lo, hi = carbody.span()
    grid = np.linspace(lo, hi, 201)
    unit = []
    for mode in carbody.modes:
        phi = np.interp(grid, mode.x, np.asarray(mode.shape) / np.max(np.abs(mode.shape)))
        unit.append(phi / (np.linalg.norm(phi) or 1.0))
    for j in range(1, len(unit)):
        for i in range(j):
            cos = abs(float(unit[i] @ unit[j]))
            if cos > MAX_SHAPE_COSINE:
                rule = (
                    f"repeats the shape of mode {i + 1} (|cosine| {cos:.3f} > "
                    f"{MAX_SHAPE_COSINE:g}): each flexible mode must be its own"
                )
                raise InputError(carbody.name, f"mode {j + 1}: shape", rule)
