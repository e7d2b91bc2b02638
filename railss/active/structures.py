r"""Controller structures: parametrised controllers with exact tangents, to be tuned.

A structure is a family of controllers ``K(θ)`` of a fixed form: named
parameters θ with start values and bounds, a realization
``(A_k(θ), B_k(θ), C_k(θ), D_k(θ))`` with signal names (the wiring of
:mod:`railss.active.closedloop`), and the derivatives of that realization with
respect to each parameter **in the realization's own state coordinates**, which
is what :func:`railss.active.loopgrad.loop_channels` needs (the closed loop uses
the matrices of a :class:`control.StateSpace` as given,
:func:`railss.active.closedloop.controller_matrices`).

* :class:`BandPassSkyhook`: at each pivot a skyhook gain behind a band-pass,
  ``F_sec_i = -g_i BP(s) v_pivot_i``, ``BP(s) = ω_h s / ((s + ω_l)(s + ω_h))``.
* :class:`StaticStructure`: a static gain linear in its parameters,
  ``D(θ) = Σ θ_j D_j``; :func:`modal_skyhook_structure` (the modal skyhook of
  :func:`railss.active.controllers.modal_skyhook`) and
  :func:`centre_skyhook_structure` (pivot skyhook and an actuator at the
  carbody centre on the velocity there) are two of them.

:func:`railss.design.tune.tune` tunes a structure over a speed range.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import control as ct

from ..errors import InputError
from ..realvalue import finite_bounds, finite_real
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle
from .controllers import check_signals, modal_skyhook, static_gain
from .plant import PIVOT_SIGNALS, SECONDARY_ACTUATORS, actuator_points

__all__ = [
    "BandPassSkyhook",
    "ControllerStructure",
    "StaticStructure",
    "centre_skyhook_structure",
    "modal_skyhook_structure",
]

SCALES = ("linear", "log")
"""How a parameter maps to the optimiser's unit interval: ``lo + u (hi - lo)`` or
``lo (hi/lo)^u`` (for corner frequencies)."""

CORNER_MAX_HZ = 1e6
"""The highest corner frequency of :class:`BandPassSkyhook`, Hz: far above any
dynamics of a vehicle, and low enough that ``ω_h ω_l`` and the tangents stay finite."""


class ControllerStructure:
    """A parametrised controller: names, start values, bounds, a realization and its tangents.

    Subclasses give :attr:`names`, :meth:`realize` and :meth:`tangents`; this
    class holds and checks the start values, bounds and scales.

    Parameters
    ----------
    start : mapping
        ``{name: value}`` for every parameter, finite real numbers.
    bounds : mapping
        ``{name: (lo, hi)}`` for every parameter; finite, ``lo < hi``, start within.
    scales : mapping, optional
        ``{name: 'linear' | 'log'}``; linear by default (log needs ``lo > 0``).

    Raises
    ------
    InputError
        Naming the parameter (or ``start``, ``bounds``, ``scales``) at fault.
    """

    names: tuple[str, ...] = ()

    def __init__(self, start: Mapping, bounds: Mapping, scales: Mapping | None = None) -> None:
        self.start = self._values("start", start)
        lo, hi = {}, {}
        for name in self._keys("bounds", bounds):
            a, b = finite_bounds(name, bounds[name])
            if not a <= self.start[name] <= b:
                raise InputError(
                    name, bounds[name], f"bounds must contain the start value {self.start[name]:g}"
                )
            lo[name], hi[name] = a, b
        self.bounds = {n: (lo[n], hi[n]) for n in self.names}
        if scales is None:
            scales = {}
        if not isinstance(scales, Mapping):
            rule = f"must be a mapping {{name: {' | '.join(map(repr, SCALES))}}}"
            raise InputError("scales", scales, rule)
        for name in scales:
            if name not in self.names:
                raise InputError(
                    "scales", name, f"is not a parameter; known: {', '.join(self.names)}"
                )
        self.scales = {n: scales.get(n, "linear") for n in self.names}
        for name, scale in self.scales.items():
            if not isinstance(scale, str) or scale not in SCALES:
                raise InputError(name, scale, f"the scale must be one of {', '.join(SCALES)}")
            if scale == "log" and lo[name] <= 0:
                raise InputError(name, self.bounds[name], "a log scale needs bounds lo > 0")

    def _keys(self, what: str, values) -> list[str]:
        if not isinstance(values, Mapping):
            raise InputError(what, values, f"must be a mapping over {', '.join(self.names)}")
        for name in values:
            if name not in self.names:
                raise InputError(what, name, f"is not a parameter; known: {', '.join(self.names)}")
        missing = [n for n in self.names if n not in values]
        if missing:
            raise InputError(what, missing[0], "is missing: every parameter needs one")
        return list(self.names)

    def _values(self, what: str, theta) -> dict[str, float]:
        """``{name: value}`` checked: every parameter, finite real numbers."""
        return {
            name: finite_real(name, theta[name], error=InputError)
            for name in self._keys(what, theta)
        }

    def realize(self, theta: Mapping) -> ct.StateSpace:
        """The controller at ``theta``, a named continuous-time StateSpace.

        Parameters
        ----------
        theta : mapping
            ``{name: value}`` for every parameter.

        Returns
        -------
        control.StateSpace
        """
        raise NotImplementedError

    def tangents(self, theta: Mapping) -> dict[str, tuple[np.ndarray, ...]]:
        """``{name: (dA_k, dB_k, dC_k, dD_k)}`` of :meth:`realize` at ``theta``.

        Parameters
        ----------
        theta : mapping
            ``{name: value}`` for every parameter.

        Returns
        -------
        dict of str to tuple of ndarray
        """
        raise NotImplementedError

    def __repr__(self) -> str:
        inner = ", ".join(f"{n}={self.start[n]:g}" for n in self.names)
        return f"{type(self).__name__}({inner})"


class BandPassSkyhook(ControllerStructure):
    r"""Skyhook at each pivot behind a band-pass: ``F_sec_i = -g_i BP(s) v_pivot_i``.

    .. math::  BP(s) = \frac{\omega_h s}{(s + \omega_l)(s + \omega_h)}, \qquad
               \omega_l = 2\pi f_l, \quad \omega_h = 2\pi f_h,

    unity gain between the corners (the skyhook ``g_i`` there), no force at
    zero frequency (no drift on a gradient) and a roll-off above ``f_h``.
    Realised per pivot as a high-pass ``s/(s + ω_l)`` then a low-pass
    ``ω_h/(s + ω_h)``: states ``x_1' = -ω_l x_1 + v``,
    ``x_2' = -ω_h ω_l x_1 - ω_h x_2 + ω_h v``, force ``-g x_2``.

    Parameters
    ----------
    start : mapping, optional
        ``g1, g2`` (N·s/m), ``f_l, f_h`` (Hz); by default 3e4, 3e4, 0.2, 10.
    bounds : mapping, optional
        By default ``g`` in [0, 1e6] N·s/m, ``f_l`` in [0.02, 8] Hz and
        ``f_h`` in [8, 100] Hz (a band as narrow as one around the first
        bending mode is within reach).  The ``f_l`` bounds must lie below the
        ``f_h`` bounds, so the corners stay ordered, and within
        (0, :data:`CORNER_MAX_HZ`] (1e6 Hz).
    scales : mapping, optional
        By default log for the corners, linear for the gains.

    Notes
    -----
    :meth:`realize` and :meth:`tangents` take any finite gains and corners
    in (0, 1e6] Hz (not only values within the bounds, which are the
    tuner's), so that every matrix is finite.
    """

    names = ("g1", "g2", "f_l", "f_h")

    def __init__(self, start=None, bounds=None, scales=None) -> None:
        start = {"g1": 3e4, "g2": 3e4, "f_l": 0.2, "f_h": 10.0} if start is None else start
        if bounds is None:
            bounds = {"g1": (0.0, 1e6), "g2": (0.0, 1e6), "f_l": (0.02, 8.0), "f_h": (8.0, 100.0)}
        scales = {"f_l": "log", "f_h": "log"} if scales is None else scales
        super().__init__(start, bounds, scales)
        if self.bounds["f_l"][1] > self.bounds["f_h"][0]:
            top = self.bounds["f_h"][0]
            rule = f"the upper bound must not exceed the lower bound of f_h, {top:g} Hz"
            raise InputError("f_l", self.bounds["f_l"], rule)
        if self.bounds["f_l"][0] <= 0:
            raise InputError("f_l", self.bounds["f_l"], "bounds must be > 0 Hz")
        if self.bounds["f_h"][1] > CORNER_MAX_HZ:
            rule = f"bounds must be at most {CORNER_MAX_HZ:g} Hz"
            raise InputError("f_h", self.bounds["f_h"], rule)

    def _blocks(self, theta):
        t = self._values("theta", theta)
        for name in ("f_l", "f_h"):
            if not 0 < t[name] <= CORNER_MAX_HZ:
                raise InputError(name, theta[name], f"must be > 0 and at most {CORNER_MAX_HZ:g} Hz")
        wl, wh = 2 * math.pi * t["f_l"], 2 * math.pi * t["f_h"]
        return t, wl, wh

    def realize(self, theta: Mapping) -> ct.StateSpace:
        """The controller at ``theta``: 4 states, ``v_pivot1, v_pivot2`` to ``F_sec1, F_sec2``.

        Parameters
        ----------
        theta : mapping
            ``{name: value}`` for every parameter.

        Returns
        -------
        control.StateSpace
        """
        import control as ct

        t, wl, wh = self._blocks(theta)
        A, B, C = np.zeros((4, 4)), np.zeros((4, 2)), np.zeros((2, 4))
        for i, g in enumerate((t["g1"], t["g2"])):
            k = 2 * i
            A[k : k + 2, k : k + 2] = [[-wl, 0.0], [-wh * wl, -wh]]
            B[k : k + 2, i] = [1.0, wh]
            C[i, k + 1] = -g
        return ct.ss(
            A, B, C + 0.0, np.zeros((2, 2)), inputs=list(PIVOT_SIGNALS[:2]),
            outputs=list(SECONDARY_ACTUATORS), name="bandpass_skyhook", dt=0,
        )  # fmt: skip

    def tangents(self, theta: Mapping) -> dict[str, tuple[np.ndarray, ...]]:
        """Exact ``(dA_k, dB_k, dC_k, dD_k)`` of :meth:`realize` (dω/df = 2π).

        Parameters
        ----------
        theta : mapping
            ``{name: value}`` for every parameter.

        Returns
        -------
        dict of str to tuple of ndarray
        """
        _, wl, wh = self._blocks(theta)
        out = {}
        for name in self.names:
            dA, dB, dC, dD = np.zeros((4, 4)), np.zeros((4, 2)), np.zeros((2, 4)), np.zeros((2, 2))
            for i in range(2):
                k = 2 * i
                if name == f"g{i + 1}":
                    dC[i, k + 1] = -1.0
                elif name == "f_l":
                    dA[k : k + 2, k] = [-2 * math.pi, -2 * math.pi * wh]
                elif name == "f_h":
                    dA[k + 1, k : k + 2] = [-2 * math.pi * wl, -2 * math.pi]
                    dB[k + 1, i] = 2 * math.pi
            out[name] = (dA, dB, dC, dD)
        return out


@dataclass(frozen=True)
class _Basis:
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    D: dict  # name -> (n_out, n_in)


class StaticStructure(ControllerStructure):
    """A static gain linear in its parameters: ``D(θ) = Σ_j θ_j D_j`` (no states).

    Parameters
    ----------
    inputs, outputs : sequence of str
        Signal names (checked against the plant of ``vehicle``).
    basis : mapping
        ``{name: D_j}``, each of shape ``(len(outputs), len(inputs))``.
    start, bounds, scales : mapping
        As for :class:`ControllerStructure`.
    vehicle : Vehicle, optional
        For the signal check; Table 1 by default.
    label : str
        The controller's system name.
    """

    def __init__(
        self,
        inputs: Sequence[str],
        outputs: Sequence[str],
        basis: Mapping,
        start: Mapping,
        bounds: Mapping,
        scales: Mapping | None = None,
        *,
        vehicle: Vehicle | None = None,
        label: str = "static_structure",
    ) -> None:
        check_signals(inputs, outputs, vehicle, name="structure")
        if not isinstance(basis, Mapping) or not basis:
            raise InputError("basis", basis, "must be a non-empty mapping {name: D_j}")
        shape = (len(outputs), len(inputs))
        mats = {}
        for name, D in basis.items():
            arr = np.asarray(D, dtype=float)
            if arr.shape != shape or not np.isfinite(arr).all():
                raise InputError("basis", name, f"must be a finite {shape[0]} x {shape[1]} matrix")
            mats[str(name)] = arr
        self.names = tuple(mats)
        self._basis = _Basis(tuple(inputs), tuple(outputs), mats)
        self.label = label
        super().__init__(start, bounds, scales)

    def realize(self, theta: Mapping) -> ct.StateSpace:
        """The static gain at ``theta``.

        Parameters
        ----------
        theta : mapping
            ``{name: value}`` for every parameter.

        Returns
        -------
        control.StateSpace
        """
        t = self._values("theta", theta)
        b = self._basis
        with np.errstate(over="ignore", invalid="ignore"):
            D = sum(t[n] * b.D[n] for n in self.names)
        if not np.isfinite(D).all():
            raise InputError("theta", t, "gives a gain Σ θ_j D_j that is not finite")
        return static_gain(D, b.inputs, b.outputs, name=self.label)

    def tangents(self, theta: Mapping) -> dict[str, tuple[np.ndarray, ...]]:
        """``dD_k/dθ_j = D_j`` (exact: the gain is linear).

        Parameters
        ----------
        theta : mapping
            ``{name: value}`` for every parameter.

        Returns
        -------
        dict of str to tuple of ndarray
        """
        self._values("theta", theta)
        b = self._basis
        ni, no = len(b.inputs), len(b.outputs)
        z = (np.zeros((0, 0)), np.zeros((0, ni)), np.zeros((no, 0)))
        return {n: (*z, b.D[n].copy()) for n in self.names}


def modal_skyhook_structure(
    vehicle: Vehicle | None = None,
    *,
    start: Mapping | None = None,
    bounds: Mapping | None = None,
    bending: bool = True,
    actuator_x: float | None = None,
) -> StaticStructure:
    """The modal skyhook of :func:`railss.active.controllers.modal_skyhook` as a structure.

    Parameters ``c_bounce`` (N·s/m), ``c_pitch`` (N·m·s/rad) and, with
    ``bending``, ``c_bending`` (N·s/m, the actuator at ``actuator_x``, the
    centre by default, on the bending part of the velocity there).  The gain
    is linear in them, so the basis is ``modal_skyhook`` at unit gains.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Table 1 by default.
    start, bounds : mapping, optional
        By default 6e4 N·s/m, 6e4 a_c² N·m·s/rad and 0 N·s/m; bounds from 0 to
        5 times ``skyhook(2e5)``'s modal gains and [0, 2e5] for the bending.
    bending : bool
        Include the carbody actuator and its bending gain.
    actuator_x : float, optional
        Position of the carbody actuator, m; the centre by default.

    Returns
    -------
    StaticStructure
    """
    v = as_vehicle(vehicle)
    names = ("c_bounce", "c_pitch", *(("c_bending",) if bending else ()))
    kw = {"actuator_x": v.L / 2 if actuator_x is None else actuator_x, "vehicle": v}
    kw = kw if bending else {"vehicle": v}
    basis, ref = {}, None
    for name in names:
        gains = {n: float(n == name) for n in names}
        K = modal_skyhook(gains["c_bounce"], gains["c_pitch"], **{**kw, **_bend(gains)})
        ref = K
        basis[name] = np.asarray(K.D, dtype=float)
    a2 = v.a_c**2
    if start is None:
        start = {"c_bounce": 6e4, "c_pitch": 6e4 * a2, **({"c_bending": 0.0} if bending else {})}
    if bounds is None:
        bounds = {"c_bounce": (0.0, 4e5), "c_pitch": (0.0, 4e5 * a2)}
        bounds = {**bounds, **({"c_bending": (0.0, 2e5)} if bending else {})}
    return StaticStructure(
        ref.input_labels, ref.output_labels, basis, start, bounds, vehicle=v, label="modal_skyhook"
    )


def _bend(gains: dict) -> dict:
    return {"c_bending": gains["c_bending"]} if "c_bending" in gains else {}


def centre_skyhook_structure(
    vehicle: Vehicle | None = None, *, start: Mapping | None = None, bounds: Mapping | None = None
) -> StaticStructure:
    """Pivot skyhook and an actuator at the carbody centre on the velocity there.

    ``F_sec_i = -g_sec v_pivot_i`` and ``F_x<L/2> = -g_centre v_centre``:
    parameters ``g_sec`` and ``g_centre``, N·s/m.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Table 1 by default.
    start, bounds : mapping, optional
        By default 3e4 and 0 N·s/m, within [0, 2e5] and [0, 1e6].

    Returns
    -------
    StaticStructure
    """
    v = as_vehicle(vehicle)
    ((force, _),) = actuator_points(v, [v.L / 2])
    inputs = [*PIVOT_SIGNALS[:2], "v_centre"]
    outputs = [*SECONDARY_ACTUATORS, force]
    sec, centre = np.zeros((3, 3)), np.zeros((3, 3))
    sec[0, 0] = sec[1, 1] = -1.0
    centre[2, 2] = -1.0
    start = {"g_sec": 3e4, "g_centre": 0.0} if start is None else start
    bounds = {"g_sec": (0.0, 2e5), "g_centre": (0.0, 1e6)} if bounds is None else bounds
    return StaticStructure(
        inputs, outputs, {"g_sec": sec, "g_centre": centre}, start, bounds,
        vehicle=v, label="centre_skyhook",
    )  # fmt: skip
