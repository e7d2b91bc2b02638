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
from numbers import Real

import numpy as np

from ..errors import InputError

__all__ = ["Actuator", "actuated_arrays", "actuated_realization", "as_actuator"]


@dataclass(frozen=True, eq=False)
class Actuator:
    """The dynamics from force command to force of every actuator.

    Parameters
    ----------
    bandwidth_hz : float, optional
        The corner ``f_a`` of the first-order lag ``1/(1 + s/(2π f_a))``, Hz, > 0.
    system : control.StateSpace or control.TransferFunction, optional
        A general model instead: continuous-time, SISO, proper, every pole in
        ``Re s < 0`` (its DC gain is the static force per unit command).

    Raises
    ------
    InputError
        For neither or both, a bandwidth that is not a finite number > 0, or
        a system that is not a stable proper continuous-time SISO LTI system.
    """

    bandwidth_hz: float | None = None
    system: object = None
    abcd: tuple = field(init=False, repr=False)
    _tf: tuple = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if (self.bandwidth_hz is None) == (self.system is None):
            raise InputError("actuator", self.bandwidth_hz, "give one of bandwidth_hz and system")
        if self.system is None:
            f = self.bandwidth_hz
            if isinstance(f, bool) or not isinstance(f, Real) or not 0 < f < math.inf:
                raise InputError("actuator_bandwidth", f, "must be a finite number > 0, Hz")
            w = 2 * math.pi * float(f)
            abcd = (np.array([[-w]]), np.array([[w]]), np.array([[1.0]]), np.zeros((1, 1)))
            object.__setattr__(self, "bandwidth_hz", float(f))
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


def _system(sys) -> tuple[tuple, tuple]:
    import control as ct

    if not isinstance(sys, ct.StateSpace | ct.TransferFunction):
        raise InputError("actuator", type(sys).__name__, "must be a control.StateSpace or TF")
    if sys.ninputs != 1 or sys.noutputs != 1 or sys.isdtime(strict=True):
        raise InputError("actuator", sys.name, "must be a continuous-time SISO system")
    tf = ct.tf(sys)
    num = np.trim_zeros(np.atleast_1d(np.asarray(tf.num[0][0], dtype=float)), "f")
    den = np.trim_zeros(np.atleast_1d(np.asarray(tf.den[0][0], dtype=float)), "f")
    if len(num) > len(den):
        raise InputError("actuator", sys.name, "must be proper")
    ss = ct.ss(sys)
    A, B, C, D = (np.asarray(getattr(ss, k), dtype=float) for k in "ABCD")
    n = A.shape[0]
    A, B, C, D = A.reshape(n, n), B.reshape(n, 1), C.reshape(1, n), D.reshape(1, 1)
    if n and np.max(np.linalg.eigvals(A).real) >= 0:
        raise InputError("actuator", sys.name, "must be stable (every pole in Re s < 0)")
    return (A, B, C, D), (num, den)


def as_actuator(actuator) -> Actuator | None:
    """An :class:`Actuator` from what the API accepts.

    Parameters
    ----------
    actuator : None, float, Actuator or control LTI system
        None for ideal actuators, a bandwidth in Hz for the first-order lag,
        an Actuator, or a SISO system (the general model).

    Returns
    -------
    Actuator or None
    """
    if actuator is None or isinstance(actuator, Actuator):
        return actuator
    if isinstance(actuator, Real) and not isinstance(actuator, bool):
        return Actuator(bandwidth_hz=actuator)
    return Actuator(system=actuator)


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
