r"""Controllers for the active suspension: skyhook, modal skyhook, and controller files.

Each constructor returns a continuous-time :class:`control.StateSpace` whose
**signal names decide the wiring** (:mod:`railss.active.plant`): its inputs are
measurable signals (``v_pivot1``, ``acc_centre``, ``v_x13p2``, ``d_sec1``,
...), its outputs actuator forces (``F_sec1``, ``F_sec2``, ``F_x<pos>``).
A force is positive when it pushes the carbody up.

* :func:`skyhook`: the textbook skyhook damper on both secondary actuators,
  ``F_sec_i = -C v_pivot_i``.
* :func:`modal_skyhook`: separate skyhook gains on the carbody bounce and
  pitch, estimated from the two pivot velocities, and a bending term from a
  carbody sensor to a carbody actuator.
* :func:`controller_from_file`: a controller ``(A, B, C, D)`` with its signal
  names, from a JSON file.

:func:`check_signals` checks a controller's names against the plant of a
vehicle.
"""

from __future__ import annotations

import json
import math
import os
import re
from numbers import Real
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import control as ct

from ..errors import InputError
from ..io.inputfile import read_input
from ..model.statespace import point_signal
from ..vehicle.argument import as_vehicle
from ..vehicle.carbody import carbody_points
from ..vehicle.params import Vehicle
from .plant import PIVOT_SIGNALS, SECONDARY_ACTUATORS, actuator_points

__all__ = [
    "check_signals",
    "controller_from_data",
    "controller_from_file",
    "modal_skyhook",
    "read_json",
    "skyhook",
    "static_gain",
]

_POINT = re.compile(r"^(w|v|acc)_(front|centre|rear|x[0-9p]+(?:e[0-9pm]+)?)$")
_FORCE = re.compile(r"^F_x[0-9p]+(?:e[0-9pm]+)?$")
_FILE_KEYS = ("A", "B", "C", "D", "inputs", "outputs")


def _gain(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
        raise InputError(name, value, "must be a finite number >= 0")
    if value < 0:
        raise InputError(name, value, "must be a finite number >= 0")
    return float(value)


def static_gain(D, inputs, outputs, *, name: str = "controller") -> ct.StateSpace:
    """A static-gain controller ``u = D y`` as a named continuous-time StateSpace.

    Parameters
    ----------
    D : array_like, shape (len(outputs), len(inputs))
        The gain, N per unit of each measured signal.
    inputs : sequence of str
        Measured signals.
    outputs : sequence of str
        Actuator forces.
    name : str
        System name.

    Returns
    -------
    control.StateSpace
        No states, ``dt = 0``.
    """
    import control as ct

    D = np.asarray(D, dtype=float).reshape(len(outputs), len(inputs)) + 0.0  # no -0.0
    return ct.ss(
        np.zeros((0, 0)), np.zeros((0, len(inputs))), np.zeros((len(outputs), 0)), D,
        inputs=list(inputs), outputs=list(outputs), name=name, dt=0,
    )  # fmt: skip


def skyhook(C: float) -> ct.StateSpace:
    """The skyhook damper on both secondary actuators: ``F_sec_i = -C v_pivot_i``.

    Each actuator pushes against the absolute vertical velocity of the carbody
    above its pivot, as a damper hooked to an inertial frame would.

    Parameters
    ----------
    C : float
        Skyhook damping per actuator, N·s/m, ``C >= 0`` (0 is the passive
        vehicle).

    Returns
    -------
    control.StateSpace
        Static gain ``-C I`` from ``v_pivot1, v_pivot2`` to ``F_sec1, F_sec2``.

    Raises
    ------
    InputError
        For a negative, non-finite or non-numeric ``C``.
    """
    C = _gain("C", C)
    return static_gain(-C * np.eye(2), PIVOT_SIGNALS[:2], SECONDARY_ACTUATORS, name="skyhook")


def modal_skyhook(
    c_bounce: float,
    c_pitch: float,
    *,
    c_bending: float = 0.0,
    sensor_x: float | None = None,
    actuator_x: float | None = None,
    vehicle: Vehicle | None = None,
) -> ct.StateSpace:
    r"""Skyhook on the carbody bounce and pitch, and a bending term at a carbody point.

    From the pivot velocities ``v_1`` (front, ``x = L/2 - a_c``) and ``v_2``
    (rear), the rigid carbody's bounce velocity and pitch rate (nose-up, eq. 1)
    are

    .. math::  \dot z_c = (v_1 + v_2)/2, \qquad \dot\theta_c = (v_1 - v_2)/(2 a_c).

    The modal forces ``F_b = -c_bounce ż_c`` and ``M = -c_pitch θ̇_c`` are shared
    by the two secondary actuators (``F_sec1 + F_sec2 = F_b``,
    ``a_c (F_sec1 - F_sec2) = M``), so ``skyhook(C)`` is
    ``modal_skyhook(2 C, 2 C a_c²)``.  The bending term pushes at the carbody
    actuator ``F_x<actuator_x>`` against the bending part of the velocity at
    ``sensor_x``: the measured ``v_<sensor_x>`` minus the rigid-body velocity
    there, ``ż_c + (L/2 - x_s) θ̇_c``:

    .. math::  F_x = -c_{bending} \left(v(x_s) - \dot z_c - (L/2 - x_s)\dot\theta_c\right).

    Parameters
    ----------
    c_bounce : float
        Bounce skyhook damping (the total of both actuators), N·s/m, >= 0.
    c_pitch : float
        Pitch skyhook damping, N·m·s/rad, >= 0.
    c_bending : float
        Bending-term gain, N·s/m, >= 0; 0 (default) leaves out the carbody
        sensor and actuator.
    sensor_x : float, optional
        Position of the bending sensor, m from the front end; defaults to
        ``actuator_x``.
    actuator_x : float, optional
        Position of the carbody actuator, m from the front end; defaults to
        the centre ``L/2``.
    vehicle : Vehicle, optional
        For ``a_c`` and ``L``; Table 1 by default.

    Returns
    -------
    control.StateSpace
        A static gain from ``v_pivot1, v_pivot2`` (and ``v_<sensor>``) to
        ``F_sec1, F_sec2`` (and ``F_x<actuator>``).

    Raises
    ------
    InputError
        For a negative or non-finite gain, or a position outside [0, L].
    """
    v = as_vehicle(vehicle)
    cb, cp = _gain("c_bounce", c_bounce), _gain("c_pitch", c_pitch)
    ck = _gain("c_bending", c_bending)
    a = v.a_c
    # rows F_sec1, F_sec2; columns v_pivot1, v_pivot2 (bounce and pitch estimates above)
    bounce = np.array([0.5, 0.5])
    pitch = np.array([1.0, -1.0]) / (2 * a)
    D = -0.5 * cb * np.array([bounce, bounce]) - cp / (2 * a) * np.array([pitch, -pitch])
    if ck == 0 and sensor_x is None and actuator_x is None:
        return static_gain(D, PIVOT_SIGNALS[:2], SECONDARY_ACTUATORS, name="modal_skyhook")
    xa = v.L / 2 if actuator_x is None else actuator_x
    xs = xa if sensor_x is None else sensor_x
    (force, xa), = actuator_points(v, [xa])  # fmt: skip
    try:
        ((label, xs),) = carbody_points(v, x=[xs])
    except InputError as exc:
        raise InputError("sensor_x", exc.value, exc.rule) from None
    rigid = bounce + (v.L / 2 - xs) * pitch  # rigid-body velocity at the sensor
    sensor = f"v_{point_signal(label)}"
    full = np.zeros((3, 3))
    full[:2, :2] = D
    full[2] = -ck * np.array([-rigid[0], -rigid[1], 1.0])
    return static_gain(
        full, [*PIVOT_SIGNALS[:2], sensor], [*SECONDARY_ACTUATORS, force], name="modal_skyhook"
    )


def _signal_x(suffix: str) -> float | None:
    if not suffix.startswith("x"):
        return None
    try:
        return float(suffix[1:].replace("p", ".").replace("m", "-"))
    except ValueError:
        return math.nan


def check_signals(inputs, outputs, vehicle: Vehicle | None = None, *, name: str = "controller"):
    """Check controller signal names against the plant of a vehicle.

    Parameters
    ----------
    inputs : sequence of str
        Controller inputs: measurable signals of :func:`railss.active.plant.plant`
        (``w_/v_/acc_<point>`` with ``<point>`` front, centre, rear or
        ``x<pos>``, or ``v_pivot1``, ``v_pivot2``, ``d_sec1``, ``d_sec2``,
        ``acc_bogie1``, ``acc_bogie2``).
    outputs : sequence of str
        Controller outputs: ``F_sec1``, ``F_sec2`` or ``F_x<pos>``.
    vehicle : Vehicle, optional
        Positions must lie on its carbody, [0, L]; Table 1 by default.
    name : str
        What the errors name (``controller``, ``--controller``, ...).

    Returns
    -------
    sensors_x : list of float
        Positions of the carbody sensors ``x<pos>`` among the inputs, m.
    actuators_x : list of float
        Positions of the carbody actuators among the outputs, m.

    Raises
    ------
    InputError
        For a name the plant does not have, a position off the carbody, or a
        name given twice.
    """
    v = as_vehicle(vehicle)
    sensors, actuators = [], []
    for kind, names, rule in (
        ("input", inputs, "w_, v_ or acc_<point> or one of " + ", ".join(PIVOT_SIGNALS)),
        ("output", outputs, "F_sec1, F_sec2 or F_x<pos>"),
    ):
        names = list(names)
        for s in names:
            if not isinstance(s, str):
                raise InputError(f"{name} {kind}", s, f"must be a signal name: {rule}")
            if names.count(s) > 1:
                raise InputError(f"{name} {kind}", s, "is given twice")
            if kind == "input":
                m = _POINT.match(s)
                ok, suffix = s in PIVOT_SIGNALS or m is not None, m.group(2) if m else ""
            else:
                ok, suffix = s in SECONDARY_ACTUATORS or _FORCE.match(s) is not None, s[2:]
            if not ok:
                raise InputError(f"{name} {kind}", s, f"is not a signal of the plant: {rule}")
            pos = _signal_x(suffix)
            if pos is not None:
                if not 0 <= pos <= v.L:
                    raise InputError(
                        f"{name} {kind}", s, f"is off the carbody: 0 <= x <= L = {v.L:g} m"
                    )
                (sensors if kind == "input" else actuators).append(pos)
    return sensors, actuators


def _matrix(key: str, value, rows: int | None, cols: int | None, option: str, path: str):
    def bad(rule):
        return InputError(option, path, f"key {key!r} {rule}")

    if not isinstance(value, list) or not all(isinstance(r, list) for r in value):
        raise bad("must be a list of rows (a list of lists of numbers)")
    if len({len(r) for r in value}) > 1:
        raise bad("has rows of different lengths")
    for r in value:
        for item in r:
            if isinstance(item, bool) or not isinstance(item, int | float):
                raise bad(f"holds {item!r}, which is not a number")
            if not math.isfinite(item):
                raise bad(f"holds {item!r}: every number must be finite (within double precision)")
    shape = (len(value), len(value[0]) if value else 0)
    if value == [] and (rows == 0 or cols == 0):
        shape = (rows or 0, cols or 0)
    if (rows is not None and shape[0] != rows) or (cols is not None and shape[1] != cols):
        want = f"{'n' if rows is None else rows} x {'n' if cols is None else cols}"
        raise bad(f"has shape {shape[0]} x {shape[1]}, but must be {want}")
    return np.array(value, dtype=float).reshape(shape)


def load_json(text: str, option: str, where: str):
    """The JSON value of a user's file; every failure an :class:`InputError`.

    Integers are read as floats (``parse_int=float``), so a 400-digit integer
    is ``inf`` (refused by the finiteness check of the matrices) and a
    5000-digit one does not reach Python's int-string limit; a document
    nested too deeply for the parser is refused.

    Parameters
    ----------
    text : str
        The file's text.
    option, where : str
        The option that named the file and the file, for the message.

    Returns
    -------
    object
    """
    try:
        return json.loads(text, parse_int=float)
    except json.JSONDecodeError as exc:
        raise InputError(
            option, where, f"is not valid JSON ({exc.msg}, line {exc.lineno})"
        ) from None
    except RecursionError:
        raise InputError(option, where, "nests JSON arrays or objects too deeply") from None


def controller_from_file(
    path: str | os.PathLike, *, vehicle: Vehicle | None = None, option: str = "path"
) -> ct.StateSpace:
    """A controller from a JSON file of its matrices and signal names.

    The file holds ``{"A": [[...]], "B": [[...]], "C": [[...]], "D": [[...]],
    "inputs": [...], "outputs": [...]}``: ``x' = A x + B y``, ``u = C x + D y``
    with ``y`` the measured signals named in ``inputs`` and ``u`` the forces
    named in ``outputs`` (N).  A static gain has ``"A": [], "B": [], "C": []``.

    Parameters
    ----------
    path : str or os.PathLike
        The file (read by :func:`railss.io.inputfile.read_input`).
    vehicle : Vehicle, optional
        The signal names are checked against its plant (positions on its
        carbody); Table 1 by default.
    option : str
        The parameter or command-line option that named the file (``--controller``);
        every error names it.

    Returns
    -------
    control.StateSpace
        Continuous time, named inputs and outputs.

    Raises
    ------
    InputError
        If the file cannot be read, is not a JSON object, misses a key or has
        one it does not know, has matrices of the wrong shape or with a
        non-finite or non-numeric entry, or names a signal the plant does not
        have; the message names the option, the file and the key.
    """
    return controller_from_data(read_json(path, option), vehicle=vehicle, option=option, where=path)


def read_json(path: str | os.PathLike, option: str = "path"):
    """The JSON value of a controller file (read by :func:`railss.io.inputfile.read_input`).

    Parameters
    ----------
    path : str or os.PathLike
    option : str
        What the errors name.

    Returns
    -------
    object
        The decoded JSON.

    Raises
    ------
    InputError
        If the file cannot be read, is not valid JSON or nests too deeply
        (:func:`load_json`).
    """
    text = read_input(path, option=option, what="controller file")
    return load_json(text, option, os.fsdecode(path))


def controller_from_data(
    data, *, vehicle: Vehicle | None = None, option: str = "path", where="file"
) -> ct.StateSpace:
    """A controller from the decoded JSON object of :func:`controller_from_file`.

    Parameters
    ----------
    data : object
        ``{"A", "B", "C", "D", "inputs", "outputs"}``.
    vehicle : Vehicle, optional
        The signal names are checked against its plant.
    option : str
        What the errors name.
    where : str or os.PathLike
        The file (or the entry of a schedule) the errors name.

    Returns
    -------
    control.StateSpace

    Raises
    ------
    InputError
        As :func:`controller_from_file`.
    """
    import control as ct

    where = os.fsdecode(where) if isinstance(where, os.PathLike | bytes) else where
    if not isinstance(data, dict):
        raise InputError(
            option, where, f"must hold a JSON object with keys {', '.join(_FILE_KEYS)}"
        )
    for key in _FILE_KEYS:
        if key not in data:
            raise InputError(option, where, f"key {key!r} is missing")
    extra = sorted(set(data) - set(_FILE_KEYS))
    if extra:
        raise InputError(option, where, f"key {extra[0]!r} is not one of {', '.join(_FILE_KEYS)}")
    names = {}
    for key in ("inputs", "outputs"):
        value = data[key]
        if not isinstance(value, list) or not value or not all(isinstance(s, str) for s in value):
            raise InputError(option, where, f"key {key!r} must be a non-empty list of signal names")
        names[key] = value
    ny, nu = len(names["inputs"]), len(names["outputs"])
    A = _matrix("A", data["A"], None, None, option, where)
    n = A.shape[0]
    if A.shape[1] != n:
        raise InputError(option, where, f"key 'A' has shape {n} x {A.shape[1]}, but must be square")
    B = _matrix("B", data["B"], n, ny, option, where)
    C = _matrix("C", data["C"], nu, n, option, where)
    D = _matrix("D", data["D"], nu, ny, option, where)
    try:
        check_signals(names["inputs"], names["outputs"], vehicle, name="controller")
    except InputError as exc:
        key = "inputs" if exc.name.endswith("input") else "outputs"
        raise InputError(option, where, f"key {key!r}: {exc.value!r} {exc.rule}") from None
    return ct.ss(
        A, B, C, D + 0.0, inputs=names["inputs"], outputs=names["outputs"],
        name="controller", dt=0,
    )  # fmt: skip
