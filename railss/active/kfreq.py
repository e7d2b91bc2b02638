r"""A controller's frequency response ``K(iω)`` in bounded memory, at any order.

``K(iω) = C_k (iωI − A_k)⁻¹ B_k + D_k`` is what every frequency-domain route
of the closed loop needs at each frequency (the direct integral of
:mod:`railss.active.loopint`, the frequency responses).  Solved directly it
costs ``16 n²`` bytes and ``n³`` work per frequency for a controller of
order ``n``: a 1000-state controller over a batch of 4096 frequencies asks
for 61 GiB.  :func:`controller_frequency` picks the route once per
controller:

* order ``n ≤`` :data:`DIRECT_ORDER`: the direct solve, in chunks of
  frequencies sized so that the chunk's arrays stay under
  :data:`railss.covariance.integral.BUDGET_BYTES` (256 MiB);
* a larger order: the diagonal (modal) form ``A_k = V Λ V⁻¹``,
  ``K(iω) = D_k + Σ_j (C_k V)_{:j} (V⁻¹B_k)_{j:} / (iω − λ_j)``, with
  ``16 n`` bytes and ``n · n_out · n_in`` work per frequency, used when the
  eigenvector matrix is well conditioned: ``‖V‖_F ‖V⁻¹‖_F ≤``
  :data:`MODAL_COND` (relative error of order ``1e-16 · cond``, below the
  integral's own tolerance);
* a larger order with an ill-conditioned (or defective) ``A_k`` is refused
  with an :class:`~railss.errors.InputError` naming the controller's order
  and the rule, before anything is allocated; the covariance method takes
  any order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..covariance.integral import BUDGET_BYTES
from ..errors import InputError

__all__ = [
    "BUDGET_BYTES",
    "DIRECT_ORDER",
    "MODAL_COND",
    "ControllerFrequency",
    "controller_frequency",
]

DIRECT_ORDER = 64
"""Largest controller order solved directly at each frequency."""

MODAL_COND = 1e6
"""Largest condition number (Frobenius) of ``A_k``'s eigenvector matrix for the modal form."""


@dataclass(frozen=True, eq=False)
class ControllerFrequency:
    """``K(iω)`` of one controller, by the route :func:`controller_frequency` chose.

    Parameters
    ----------
    D : ndarray, shape (n_out, n_in)
        The feedthrough ``D_k``.
    route : {'static', 'direct', 'modal'}
    parts : tuple
        ``(A_k, B_k, C_k)`` for ``'direct'``; ``(λ, C_k V, V⁻¹ B_k)`` for ``'modal'``.
    chunk : int
        Frequencies per chunk (the arrays of a chunk stay under
        :data:`railss.covariance.integral.BUDGET_BYTES`).
    """

    D: np.ndarray
    route: str
    parts: tuple
    chunk: int

    def __call__(self, w) -> np.ndarray:
        """``K(iω)`` at the angular frequencies ``w``.

        Parameters
        ----------
        w : array_like
            Angular frequencies, rad/s.

        Returns
        -------
        ndarray, complex, shape (len(w), n_out, n_in)
        """
        w = np.atleast_1d(np.asarray(w, dtype=float))
        out = np.empty((len(w), *self.D.shape), dtype=complex)
        out[:] = self.D
        if self.route == "static":
            return out
        for i in range(0, len(w), self.chunk):
            s = 1j * w[i : i + self.chunk]
            if self.route == "direct":
                Ak, Bk, Ck = self.parts
                Z = s[:, None, None] * np.eye(Ak.shape[0]) - Ak
                out[i : i + len(s)] += Ck @ np.linalg.solve(
                    Z, np.broadcast_to(Bk, (len(s), *Bk.shape))
                )
            else:
                lam, CV, VB = self.parts
                out[i : i + len(s)] += ((1.0 / (s[:, None] - lam))[:, None, :] * CV) @ VB
        return out


def controller_frequency(K: tuple, *, name: str = "controller") -> ControllerFrequency:
    """The frequency response of ``K = (A_k, B_k, C_k, D_k)`` in bounded memory.

    Parameters
    ----------
    K : tuple of ndarray
        ``(A_k, B_k, C_k, D_k)``.
    name : str
        What an error names.

    Returns
    -------
    ControllerFrequency

    Raises
    ------
    InputError
        For an order above :data:`DIRECT_ORDER` whose eigenvector matrix is
        singular or has a condition number above :data:`MODAL_COND`.
    """
    Ak, Bk, Ck, Dk = (np.asarray(a, dtype=float) for a in K)
    n = Ak.shape[0]
    if n == 0:
        return ControllerFrequency(Dk, "static", (), 1)
    if n <= DIRECT_ORDER:
        # the shifted matrix, its LU copy, the right-hand side and the solution
        per = 16 * (3 * n * n + 2 * n * Bk.shape[1])
        return ControllerFrequency(Dk, "direct", (Ak, Bk, Ck), max(1, BUDGET_BYTES // 2 // per))
    lam, V = np.linalg.eig(Ak)
    try:
        V_inv = np.linalg.inv(V)
        cond = float(np.linalg.norm(V) * np.linalg.norm(V_inv))
    except np.linalg.LinAlgError:
        cond = np.inf
    if not cond <= MODAL_COND:
        raise InputError(
            name,
            f"order {n}",
            f"is above {DIRECT_ORDER} and its A is not diagonalisable to the accuracy the "
            f"direct integral needs (eigenvector condition number {cond:.3g} > {MODAL_COND:.0e}): "
            "use the covariance method (--method covariance), which takes any order",
        )
    per = 16 * (n + 2 * n * max(Ck.shape[0], Bk.shape[1]))
    return ControllerFrequency(
        Dk, "modal", (lam, Ck @ V, V_inv @ Bk), max(1, BUDGET_BYTES // 2 // per)
    )
