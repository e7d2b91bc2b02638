r"""The closed loop's comfort entries at many speeds: the variances at the points, not all of Σ.

:func:`railss.comfort` with a controller needs, per speed, the weighted
acceleration's variance ``phi(x) Σ phi(x)ᵀ`` at each point and, of the
actuator signals, the forces' and strokes' variances and each actuator's
``E[F v]`` (:func:`railss.active.actuator_columns.actuator_block`).  Each is
a fixed linear map of the entries of the batched residue form
(:func:`railss.covariance.kernel.residue_kernel`), so the map is applied to
the fixed poles' table once per closed loop and set of points, and each
speed's product has as many columns as there are values asked for (3 points
and 6-8 actuator entries, against the 31-46 entries of the two blocks).
The shaping poles' part is taken with ``G_j`` at the points and at the
actuator signals, at the entries the values read.  Speeds of
:func:`railss.active.loopbatch.loop_fallback_speeds`, ill-conditioned loops
and the Lyapunov and integral methods take
:func:`railss.active.loopbatch.loop_covariance_batch` and read the same
values from it.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..covariance.heap import settle_heap
from ..covariance.kernel import kernel_values
from ..covariance.tables import KernelTables
from ..track.excitation import closed_loop_track, shaping_factor
from .closedloop import ClosedLoop
from .loopbatch import loop_batch_tables, loop_covariance_batch, loop_fallback_speeds

__all__ = ["actuator_entries", "loop_point_batch"]


def actuator_entries(cl: ClosedLoop) -> tuple[np.ndarray, np.ndarray]:
    """The entries of the actuator-signal covariance that the actuator table reads.

    Parameters
    ----------
    cl : ClosedLoop

    Returns
    -------
    rows, cols : ndarray of int
        ``(i, i)`` for each force and both secondary deflections, then
        ``(i, f + 2 + i)`` (force and its relative velocity, the mean power)
        for each of the f actuators (the signal order of ``cl.aux_names``).
    """
    f = len(cl.actuators)
    diag = np.arange(f + 2)
    return (np.concatenate([diag, np.arange(f)]), np.concatenate([diag, f + 2 + np.arange(f)]))


class _PointTables(NamedTuple):
    """The kernel's tables mapped to the values asked for."""

    kernel: KernelTables  # G_j at the points and at the actuator signals the values read
    T: np.ndarray  # (rows of the lag table, n_points + n_aux)
    u: np.ndarray  # the outputs (u, w) of each value: (p, p) at a point, then the actuator
    w: np.ndarray  # entries (i, i) and (F_i, v_i), in the order of actuator_entries


def _point_tables(cl: ClosedLoop, phi: np.ndarray) -> _PointTables:
    key = ("_point_tables", phi.tobytes(), phi.shape)
    cached = cl.__dict__.get(key)
    if cached is not None:
        return cached
    tb = loop_batch_tables(cl)
    nc, m = cl.n_carbody, tb.De.shape[1]
    acc = tb.rows < nc  # the acceleration block's entries i <= j come first
    ra, ca = tb.rows[acc], tb.cols[acc]
    # phi Σ phiᵀ = Σ_{i <= j} (2 - δ_ij) phi_i phi_j Σ_ij
    form = ((2.0 - (ra == ca)) * phi[:, ra] * phi[:, ca]).T
    ar, ac = actuator_entries(cl)
    where = {(int(i), int(j)): n for n, (i, j) in enumerate(zip(tb.rows, tb.cols, strict=True))}
    aux = np.array([where[(nc + int(i), nc + int(j))] for i, j in zip(ar, ac, strict=True)])
    T = np.concatenate([tb.T[:, acc] @ form, tb.T[:, aux]], axis=1)
    # G_j's outputs: the points (phi of the accelerations), then the actuator signals
    out = np.zeros((m, len(phi) + m - nc))
    out[:nc, : len(phi)] = phi.T
    out[nc:, len(phi) :] = np.eye(m - nc)
    R = (tb.kernel.R.reshape(-1, 4, m) @ out).reshape(len(tb.kernel.R), -1)
    npt = len(phi)
    u, w = np.concatenate([np.arange(npt), npt + ar]), np.concatenate([np.arange(npt), npt + ac])
    result = _PointTables(tb.kernel._replace(R=R), T, u, w)
    cl.__dict__[key] = result
    return result


def loop_point_batch(
    cl: ClosedLoop, V, track, phi, method: str = "covariance"
) -> tuple[np.ndarray, np.ndarray]:
    """The variances at the points and the actuator table's entries, at many speeds.

    The values :func:`railss.active.loopbatch.loop_covariance_batch` gives
    through ``phi Σ phiᵀ`` and :func:`actuator_entries`, from the entries
    they need only (the other entries of the actuator block are NaN).

    Parameters
    ----------
    cl : ClosedLoop
    V : array_like of float
        Speeds, m/s.
    track : float, str or TrackSpectrum
        As for :func:`railss.active.loopbatch.loop_covariance_batch`.
    phi : ndarray, shape (n_points, nc)
        The carbody shapes at the points (``PreparedModel.shapes``).
    method : {'covariance', 'lyapunov', 'integral'}
        As for :func:`railss.active.loopbatch.loop_covariance_batch`.

    Returns
    -------
    var : ndarray, shape (len(V), n_points)
        Variance of the weighted vertical acceleration at each point, (m/s²)².
    aux : ndarray, shape (len(V), m, m)
        The actuator-signal covariance at the entries of :func:`actuator_entries`
        (both triangles), NaN elsewhere.
    """
    V = np.atleast_1d(np.asarray(V, dtype=float))
    phi = np.ascontiguousarray(phi, dtype=float)
    spec, method = closed_loop_track(track, method)
    ma, npt = len(cl.aux_names), len(phi)
    ar, ac = actuator_entries(cl)
    var, entries = np.empty((len(V), npt)), np.empty((len(V), len(ar)))
    if method != "covariance" or not cl.residue_form_ok:
        slow = np.ones(len(V), dtype=bool)
    else:
        settle_heap()  # the chunks' temporaries from the heap (railss.covariance.heap)
        slow = loop_fallback_speeds(cl, V, spec)
    if slow.any():
        S, X = loop_covariance_batch(cl, V[slow], spec, method)
        var[slow] = np.einsum("pa,nab,pb->np", phi, S, phi)
        entries[slow] = X[:, ar, ac]
    if not slow.all():
        fast = ~slow if slow.any() else slice(None)  # a slice: no copies
        pt = _point_tables(cl, phi)
        values = kernel_values(pt.kernel, V[fast], shaping_factor(spec), pt.T, (pt.u, pt.w))
        var[fast], entries[fast] = values[:, :npt], values[:, npt:]
    aux = np.full((len(V), ma, ma), np.nan)
    aux[:, ar, ac] = entries
    aux[:, ac, ar] = entries
    return var, aux
