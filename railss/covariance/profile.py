"""The maximum of the weighted-acceleration variance along the carbody (eqs. 1, 29).

The variance at ``x`` is the quadratic form ``phi(x) Σ phi(x)ᵀ`` of the mode
shapes: one matrix product on a grid, then Newton's method on its derivative.
"""

from __future__ import annotations

import numpy as np

from ..model.prepared import PreparedModel
from ..vehicle.carbody import mode_shapes
from .kernel import rowwise_product

__all__ = ["point_variances", "variance_max"]


def _shape_rows(L: float, carbody, x: np.ndarray, nb: int, upto: int) -> np.ndarray:
    """phi(x) of :func:`railss.model.eom.carbody_shape` and its derivatives d/dx.

    ``phi = (1, L/2 - x, phi_n(x))`` (eq. 1, x from the front end; for the
    beam ``phi_n(x) = X_n(L - x)``).  Shape ``(upto + 1, len(x), 2 + nb)``.
    """
    out = np.zeros((upto + 1, len(x), 2 + nb))
    out[0, :, 0] = 1.0
    out[0, :, 1] = L / 2 - x
    if upto >= 1:
        out[1, :, 1] = -1.0
    if nb:
        X = mode_shapes(carbody, L, x, nb, upto)  # (upto + 1, nb, len(x))
        out[:, :, 2:] = np.swapaxes(X, 1, 2)
    return out


def point_variances(S: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Variances ``phi_p Σ phi_pᵀ`` at fixed points, for each Σ (eq. 1).

    One row-by-matrix product per Σ (:func:`railss.covariance.batched.rowwise_product`), so
    that a Σ gives bitwise the same variances in a comfort call or in a sweep.

    Parameters
    ----------
    S : ndarray, shape (n, nc, nc)
        Covariances of the weighted carbody-coordinate accelerations.
    phi : ndarray, shape (P, nc)
        Shape rows of the points (:func:`railss.model.eom.carbody_shape`).

    Returns
    -------
    ndarray, shape (n, P)
    """
    form = (phi[:, :, None] * phi[:, None, :]).reshape(len(phi), -1)
    return rowwise_product(np.asarray(S).reshape(len(S), -1), form.T)


def _grid_form(pm: PreparedModel, x: np.ndarray) -> np.ndarray:
    """Rows ``phi_a(x) phi_b(x)`` on a grid: ``variance = Σ.ravel() @ rows.T`` (kept on ``pm``)."""
    grid = np.ascontiguousarray(x, float).tobytes()
    return pm.derived(("profile.grid", grid), lambda: _grid_rows(pm, np.frombuffer(grid)))


def _grid_rows(pm: PreparedModel, x: np.ndarray) -> np.ndarray:
    phi = _shape_rows(pm.vehicle.L, pm.vehicle.carbody, x, pm.n_bending, 0)[0]
    return (phi[:, :, None] * phi[:, None, :]).reshape(len(x), -1)


def variance_max(
    pm: PreparedModel, S: np.ndarray, x: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Variance on the grid x and its maximum along the carbody, for each Σ in S.

    The variance ``f(x) = phi(x) Σ phi(x)ᵀ`` is evaluated on the grid as one
    matrix product; from the largest grid value, Newton's method on
    ``f'(x) = 2 phi' Σ phiᵀ`` (with ``f'' = 2 (phi'' Σ phiᵀ + phi' Σ phi'ᵀ)``)
    locates the maximum inside the neighbouring grid interval, safeguarded
    by bisection of a bracket on the sign of ``f'``.  A maximum at an end of
    the carbody, where ``f'`` points outward, is the end itself.

    Parameters
    ----------
    pm : PreparedModel
        The vehicle and carbody model that Σ belongs to.
    S : ndarray, shape (n, nc, nc)
        Covariances of the weighted carbody-coordinate accelerations.
    x : ndarray
        Grid of positions from the front end, m, increasing.

    Returns
    -------
    f_grid : ndarray, shape (n, len(x))
        The variance on the grid.
    x_max, f_max : ndarray, shape (n,)
        Location (m) and value of the maximum.
    """
    vehicle, nb = pm.vehicle, pm.n_bending
    n, m, L = len(S), len(x), vehicle.L
    if n == 0:
        return np.empty((0, m)), np.empty(0), np.empty(0)
    Sf = S.reshape(n, -1)
    grid = rowwise_product(Sf, _grid_form(pm, x).T)
    i = np.argmax(grid, axis=1)
    f_max = grid[np.arange(n), i]
    t = x[i].astype(float)
    lo, hi = x[np.maximum(i - 1, 0)].astype(float), x[np.minimum(i + 1, m - 1)].astype(float)
    active = np.ones(n, dtype=bool)
    for _ in range(60):
        t_old = t
        rows = _shape_rows(L, vehicle.carbody, t, nb, 2)  # (3, n, nc)
        S_phi = np.sum(S * rows[0][:, None, :], axis=2)
        S_dphi = np.sum(S * rows[1][:, None, :], axis=2)
        f1 = 2 * np.sum(rows[1] * S_phi, axis=1)
        f2 = 2 * (np.sum(rows[2] * S_phi, axis=1) + np.sum(rows[1] * S_dphi, axis=1))
        up = f1 > 0  # the maximum lies to the right of t
        lo = np.where(up, t, lo)
        hi = np.where(up, hi, t)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = t - f1 / f2
        ok = (f2 < 0) & (newton > lo) & (newton < hi)
        t_new = np.where(ok, newton, (lo + hi) / 2)
        # each curve stops on its own (so a batch gives bitwise what one Σ gives);
        # after a Newton step the error is ~ step² / L
        t = np.where(active, t_new, t)
        active &= np.abs(t_new - t_old) > 1e-8 * L
        if not active.any():
            break
    phi = _shape_rows(L, vehicle.carbody, t, nb, 0)[0]
    f_t = np.sum(phi * np.sum(S * phi[:, None, :], axis=2), axis=1)
    better = f_t > f_max
    return grid, np.where(better, t, x[i]), np.where(better, f_t, f_max)
