"""Comfort indices of a weighted record: EN 12299's 5-s windows and continuous comfort, the VDV.

Functions of sampled accelerations only (no vehicle): the consecutive 5-s
r.m.s. values and ``6 a_ZP95`` of EN 12299's simplified method (eq. 26), the
sliding 5-s r.m.s. of its continuous comfort Cc, and ISO 2631-1's vibration
dose value.  :func:`railss.timedomain.run.simulate` applies them to its record.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = [
    "RMS_WINDOW",
    "n_mv_en12299",
    "sliding_rms",
    "vibration_dose",
    "window_rms",
]

RMS_WINDOW = 5.0
"""Length of the r.m.s. windows of EN 12299's simplified method, s."""


def window_rms(a: np.ndarray, dt: float, window: float = RMS_WINDOW) -> np.ndarray:
    """r.m.s. of consecutive, non-overlapping windows of a record (EN 12299: 5 s).

    Parameters
    ----------
    a : ndarray, shape (N,) or (N, P)
        Weighted acceleration samples, m/s².
    dt : float
        Sampling interval, s.
    window : float
        Window length, s; an incomplete last window is dropped.

    Returns
    -------
    ndarray, shape (n_windows,) or (n_windows, P)
        r.m.s. of each complete window, m/s².
    """
    a = np.asarray(a, dtype=float)
    n = round(window / dt)
    k = a.shape[0] // n
    if k < 1:
        raise InputError("record", f"{a.shape[0] * dt:g} s", f"must hold one {window:g}-s window")
    return np.sqrt(np.mean(a[: k * n].reshape(k, n, *a.shape[1:]) ** 2, axis=1))


def sliding_rms(a: np.ndarray, dt: float, window: float = RMS_WINDOW) -> np.ndarray:
    """r.m.s. over a window that slides one sample at a time (EN 12299's Cc: 5 s).

    Value k is the r.m.s. of samples ``k`` to ``k + n - 1``, ``n = round(window / dt)``:
    the continuous comfort at the time of sample ``k + n - 1`` (the window ends there).

    Parameters
    ----------
    a : ndarray, shape (N,) or (N, P)
        Weighted acceleration samples, m/s².
    dt : float
        Sampling interval, s.
    window : float
        Window length, s.

    Returns
    -------
    ndarray, shape (N - n + 1,) or (N - n + 1, P)
        r.m.s. of each window, m/s².
    """
    a = np.asarray(a, dtype=float)
    n = round(window / dt)
    if a.shape[0] < n:
        raise InputError("record", f"{a.shape[0] * dt:g} s", f"must hold one {window:g}-s window")
    c = np.concatenate([np.zeros((1, *a.shape[1:])), np.cumsum(a**2, axis=0)])
    return np.sqrt(np.clip((c[n:] - c[:-n]) / n, 0.0, None))


def vibration_dose(a: np.ndarray, dt: float) -> np.ndarray:
    """Vibration dose value ``(∫ a⁴ dt)^(1/4)`` of a weighted record (ISO 2631-1, m/s^1.75).

    Parameters
    ----------
    a : ndarray, shape (N,) or (N, P)
        Weighted acceleration samples (Wk), m/s²; the integral is ``Σ a⁴ dt``.
    dt : float
        Sampling interval, s.

    Returns
    -------
    ndarray, shape () or (P,)
        VDV per point, m/s^1.75.
    """
    return (np.sum(np.asarray(a, dtype=float) ** 4, axis=0) * dt) ** 0.25


def n_mv_en12299(a: np.ndarray, dt: float) -> np.ndarray:
    """EN 12299's simplified vertical index ``6 a_ZP95`` (eq. 26) of a weighted record.

    ``a_ZP95`` is the 95th percentile (linear interpolation between order
    statistics) of the 5-s r.m.s. values of :func:`window_rms`.

    Parameters
    ----------
    a : ndarray, shape (N,) or (N, P)
        Weighted acceleration samples, m/s².
    dt : float
        Sampling interval, s.

    Returns
    -------
    ndarray, shape () or (P,)
        ``6 a_ZP95`` per point.
    """
    return 6 * np.percentile(window_rms(a, dt), 95, axis=0)
