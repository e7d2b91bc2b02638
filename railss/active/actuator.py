r"""Actuator dynamics: each actuator's force follows its command through an LTI model.

An ideal actuator delivers the commanded force.  A real one lags it; the
first-order model of :class:`Actuator`,

.. math::  F(s) = \frac{1}{1 + s/\omega_a}\, u(s), \qquad \omega_a = 2\pi f_a,

(``f_a`` the bandwidth, Hz) is the default, and any stable, proper SISO
python-control system ``G(s)`` may stand in its place
(``Actuator(system=G)``, the same model on every actuator).  The model acts
on each force the controller commands, so it is a series connection on the
controller's outputs: :func:`actuated_realization` gives the controller as
the vehicle sees it (command controller then actuator), which the exact
closed loop (:func:`railss.active.closedloop.closed_loop`), the direct
integral, the time domain and the sweeps take unchanged;
:func:`actuated_arrays` puts the actuator states into a plant (the control
plant of :func:`railss.active.plant.plant_matrices`, the design plant of
:func:`railss.design.pade.design_plant_matrices`), whose force inputs then
become commands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from decimal import Decimal
from numbers import Real

import numpy as np

from ..errors import InputError
from ..realvalue import finite_real

__all__ = [
    "BANDWIDTH_MAX_HZ",
    "BANDWIDTH_MIN_HZ",
    "Actuator",
    "actuated_arrays",
    "actuated_realization",
    "as_actuator",
]


BANDWIDTH_MIN_HZ = 1e-3
"""Slowest actuator accepted, Hz: a lag of 159 s, far below the 0.4 Hz at which Wa·Wb starts."""

BANDWIDTH_MAX_HZ = 1e5
"""Fastest actuator accepted, Hz: 1000 times Wa·Wb's 100 Hz limit (an ideal one is None)."""

_BANDS = f"{BANDWIDTH_MIN_HZ:g} to {BANDWIDTH_MAX_HZ:g}"


@dataclass(frozen=True, eq=False)
class Actuator:
    """The dynamics from force command to force of every actuator.

    Parameters
    ----------
    bandwidth_hz : float, optional
        The corner ``f_a`` of the first-order lag ``1/(1 + s/(2π f_a))``, Hz,
        from :data:`BANDWIDTH_MIN_HZ` = 1e-3 to :data:`BANDWIDTH_MAX_HZ` = 1e5
        (slower forces hardly follow any command in the comfort band
        0.4-100 Hz, faster ones are ideal there to 1e-6: give no actuator).
    system : control.StateSpace or control.TransferFunction, optional
        A general model instead: continuous-time, SISO, proper, with finite
        real coefficients and every pole ``s`` in the same range as the lag's
        ``-2π f_a``: ``Re s <= -2π·1e-3`` rad/s (decays within 159 s) and
        ``|s| <= 2π·1e5`` rad/s (its DC gain is the static force per unit
        command).

    Raises
    ------
    InputError
        Naming ``bandwidth_hz`` or ``system``: for neither or both, a bandwidth
        that is not a real number in the range above, or a system that is not
        a proper continuous-time SISO LTI system with finite coefficients and
        its poles in the range above.
    """

    bandwidth_hz: float | None = None
    system: object = None
    abcd: tuple = field(init=False, repr=False)
    _tf: tuple = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if (self.bandwidth_hz is None) == (self.system is None):
            given = {"bandwidth_hz": self.bandwidth_hz, "system": self.system}
            rule = "give one of bandwidth_hz and system"
            raise InputError("bandwidth_hz" if self.system is None else "system", given, rule)
        if self.system is None:
            f = _bandwidth(self.bandwidth_hz)
            w = 2 * math.pi * f
            abcd = (np.array([[-w]]), np.array([[w]]), np.array([[1.0]]), np.zeros((1, 1)))
            object.__setattr__(self, "bandwidth_hz", f)
            object.__setattr__(self, "_tf", (np.array([1.0]), np.array([1.0 / w, 1.0])))
        else:
            abcd, tf = _system(self.system)
            object.__setattr__(self, "_tf", tf)
        for a in abcd:
            a.setflags(write=False)
        object.__setattr__(self, "abcd", abcd)

    @property
    def key(self) -> tuple:
        """A hashable key of the model (its realization)."""
        return tuple(a.tobytes() for a in self.abcd) + tuple(a.shape for a in self.abcd)

    @property
    def n_states(self) -> int:
        """States per actuator."""
        return self.abcd[0].shape[0]

    def response(self, omega) -> np.ndarray:
        """The actuator's frequency response ``G(iω)`` from its polynomials (not the realization).

        Parameters
        ----------
        omega : array_like
            Angular frequencies, rad/s.

        Returns
        -------
        ndarray, complex
        """
        s = 1j * np.asarray(omega, dtype=float)
        num, den = self._tf
        return np.polyval(num, s) / np.polyval(den, s)

    def describe(self) -> str:
        """The model in words.

        Returns
        -------
        str
            ``first-order lag, 10 Hz`` or ``LTI model, n states``.
        """
        if self.bandwidth_hz is not None:
            return f"first-order lag, {self.bandwidth_hz:g} Hz"
        return f"LTI model, {self.n_states} states"


def _bandwidth(value) -> float:
    """The bandwidth as a float in the accepted range, Hz, else an InputError."""
    rule = f"must be a real number from {_BANDS} Hz (for ideal actuators give none)"
    try:
        f = finite_real("bandwidth_hz", value, error=InputError)
    except InputError:
        raise InputError("bandwidth_hz", value, rule) from None
    if not BANDWIDTH_MIN_HZ <= f <= BANDWIDTH_MAX_HZ:
        raise InputError("bandwidth_hz", value, rule)
    return f


def _finite(arrays, sys) -> list:
    """The arrays as real float arrays, else an InputError naming ``system``."""
    out = []
    for a in arrays:
        a = np.asarray(a)
        if a.dtype == object or np.iscomplexobj(a):
            raise InputError("system", sys, "must have real coefficients")
        a = a.astype(float)
        if not np.all(np.isfinite(a)):
            raise InputError("system", sys, "must have finite coefficients (no NaN or inf)")
        out.append(a)
    return out


def _check_poles(poles, sys) -> None:
    """Refuse poles outside the bandwidth range (see :class:`Actuator`)."""
    w_min, w_max = 2 * math.pi * BANDWIDTH_MIN_HZ, 2 * math.pi * BANDWIDTH_MAX_HZ
    if not np.all(np.isfinite(poles)):
        raise InputError("system", sys, f"must have poles of at most {w_max:.6g} rad/s")
    if len(poles) and np.max(poles.real) >= 0:
        raise InputError("system", sys, "must be stable (every pole in Re s < 0)")
    if len(poles) and np.max(poles.real) > -w_min:
        raise InputError(
            "system", sys, f"must have every pole s with Re s <= -{w_min:.6g} rad/s "
            f"(2π·{BANDWIDTH_MIN_HZ:g} Hz: it decays within {1 / w_min:.3g} s)",
        )  # fmt: skip
    if len(poles) and np.max(np.abs(poles)) > w_max:
        raise InputError(
            "system", sys, f"must have every pole s with |s| <= {w_max:.6g} rad/s "
            f"(2π·{BANDWIDTH_MAX_HZ:g} Hz; for ideal actuators give none)",
        )  # fmt: skip


def _roots(den: np.ndarray) -> np.ndarray:
    """The roots of a polynomial with finite coefficients, inf where they overflow."""
    if len(den) < 2:
        return np.zeros(0)
    try:
        return np.roots(den)
    except np.linalg.LinAlgError:  # the monic coefficients overflow
        return np.full(1, np.inf)


def _system(sys) -> tuple[tuple, tuple]:
    import control as ct

    if not isinstance(sys, ct.StateSpace | ct.TransferFunction):
        raise InputError("system", sys, "must be a control.StateSpace or TransferFunction")
    if sys.ninputs != 1 or sys.noutputs != 1 or sys.isdtime(strict=True):
        raise InputError("system", sys, "must be a continuous-time SISO system")
    # every coefficient finite before python-control converts the system (NaN hangs slycot)
    with np.errstate(all="ignore"):
        if isinstance(sys, ct.TransferFunction):
            num, den = _num_den(sys, sys)
            if not len(den):
                raise InputError("system", sys, "must have a nonzero denominator")
            if len(num) > len(den):
                raise InputError("system", sys, "must be proper")
            _check_poles(_roots(den), sys)
            ss = ct.ss(sys)
        else:
            ss = sys
        A, B, C, D = _finite((getattr(ss, k) for k in "ABCD"), sys)
        n = A.shape[0]
        A, B, C, D = A.reshape(n, n), B.reshape(n, 1), C.reshape(1, n), D.reshape(1, 1)
        try:
            poles = np.linalg.eigvals(A)
        except np.linalg.LinAlgError:
            poles = np.full(1, np.inf)
        _check_poles(poles, sys)
        if isinstance(sys, ct.StateSpace):
            num, den = _num_den(ct.tf(sys), sys)
    return (A, B, C, D), (num, den)


def _num_den(tf, sys) -> tuple[np.ndarray, np.ndarray]:
    """The numerator and denominator of a SISO transfer function, finite, leading zeros off."""
    num, den = _finite((tf.num[0][0], tf.den[0][0]), sys)
    return np.trim_zeros(np.atleast_1d(num), "f"), np.trim_zeros(np.atleast_1d(den), "f")


def as_actuator(actuator) -> Actuator | None:
    """An :class:`Actuator` from what the API accepts.

    Parameters
    ----------
    actuator : None, float, Actuator or control LTI system
        None for ideal actuators, a bandwidth in Hz for the first-order lag
        (1e-3 to 1e5 Hz), an Actuator, or a SISO system (the general model,
        its poles in the same range: see :class:`Actuator`).

    Returns
    -------
    Actuator or None

    Raises
    ------
    InputError
        Naming ``actuator``, for a value that :class:`Actuator` refuses.
    """
    if actuator is None or isinstance(actuator, Actuator):
        return actuator
    number = isinstance(actuator, Real | np.ndarray) and not isinstance(actuator, bool | np.bool_)
    try:
        if number or isinstance(actuator, Decimal):
            return Actuator(bandwidth_hz=actuator)
        return Actuator(system=actuator)
    except InputError as exc:
        raise InputError("actuator", actuator, exc.rule) from None


def actuated_realization(K: tuple, actuator: Actuator | None) -> tuple:
    """A controller realization followed by the actuator on each of its outputs.

    With ``x_k' = A_k x_k + B_k y``, ``u = C_k x_k + D_k y`` and, per output,
    ``x_a' = A_a x_a + B_a u``, ``F = C_a x_a + D_a u``, the states
    ``[x_k; x_a]`` give ``F`` from ``y``.

    Parameters
    ----------
    K : tuple of ndarray
        ``(A_k, B_k, C_k, D_k)``.
    actuator : Actuator or None
        None returns ``K``.

    Returns
    -------
    tuple of ndarray
        ``(A, B, C, D)`` from the measured signals to the forces.
    """
    if actuator is None:
        return K
    Ak, Bk, Ck, Dk = K
    Aa, Ba, Ca, Da = actuator.abcd
    nu = Ck.shape[0]
    eye = np.eye(nu)
    A2, B2, C2, D2 = (np.kron(eye, a) for a in (Aa, Ba, Ca, Da))
    nk, na = Ak.shape[0], A2.shape[0]
    A = np.block([[Ak, np.zeros((nk, na))], [B2 @ Ck, A2]])
    B = np.vstack([Bk, B2 @ Dk])
    C = np.hstack([D2 @ Ck, C2])
    return A, B, C, D2 @ Dk


def actuated_arrays(A, B, C, D, force_cols, actuator: Actuator | None, keep_rows=()):
    """A plant whose force inputs become commands through the actuator model.

    The forces ``F = C_a x_a + D_a u`` of new states ``x_a' = A_a x_a + B_a u``
    replace the inputs ``force_cols``; the rows ``keep_rows`` (a penalty on
    the command, such as ``z_F = ρ u`` of a design plant) keep reading ``u``.

    Parameters
    ----------
    A, B, C, D : ndarray
        The plant.
    force_cols : sequence of int
        Columns of B and D that are forces.
    actuator : Actuator or None
        None returns the plant unchanged.
    keep_rows : sequence of int
        Output rows that keep the command.

    Returns
    -------
    A, B, C, D : ndarray
        States ``[x; x_a]`` (the actuator states last, actuator by actuator).
    """
    if actuator is None:
        return A, B, C, D
    cols = list(force_cols)
    Aa, Ba, Ca, Da = actuator.abcd
    nf = len(cols)
    eye = np.eye(nf)
    A2, B2, C2, D2 = (np.kron(eye, a) for a in (Aa, Ba, Ca, Da))
    n, na = A.shape[0], A2.shape[0]
    BF, DF = B[:, cols], D[:, cols]
    An = np.block([[A, BF @ C2], [np.zeros((na, n)), A2]])
    Bn = np.vstack([B.copy(), np.zeros((na, B.shape[1]))])
    Bn[:n, cols] = BF @ D2
    Bn[n:, cols] = B2
    Cn = np.hstack([C, DF @ C2])
    Dn = D.copy()
    Dn[:, cols] = DF @ D2
    keep = list(keep_rows)
    if keep:
        Cn[keep, n:] = 0.0
        Dn[np.ix_(keep, cols)] = DF[keep]
    return An, Bn, Cn, Dn
