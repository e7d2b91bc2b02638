r"""The batched residue form's kernel: covariance entries at a chunk of speeds from fixed tables.

The passive vehicle (:mod:`railss.covariance.batched`) and the closed loop
(:mod:`railss.active.loopbatch`) share the arithmetic of eq. (29) in the
residue form.  Only the two shaping-filter poles ``-a = -V Ω_c`` and
``-b = -V Ω_r`` of eq. (25) depend on the speed, so with the fixed poles p
(vehicle or closed loop, and the weighting) and their residues ``r_jp`` the
covariance entries at a speed are

* ``c(V) @ T``: the coefficients ``c = e^{p d/V} F(p) F(-p)`` at the five
  axle-pair lags d, times a speed-independent table T (the lag sums of
  ``w r_jp G_k(-p)ᵀ``, or any fixed linear map of them);
* plus the shaping poles' part ``κ_a e^{-Ω_c d_jk} G_j(-a) G_k(a)ᵀ``
  (likewise b), ``κ_a = g² / ((b - a) 2a (a + b))``, which needs ``G_j`` at
  the four real points ``∓a``, ``∓b``.

The kernel works with the speed along the last axis, so that each
elementwise step runs over contiguous rows; it reuses the reciprocals
``R_q(p) = 1/(s_q - p)`` at the four points for ``F(p) F(-p)``
(``(a² - p²)(b² - p²) = 1 / (R(-a) R(a) R(-b) R(b))``), takes ``κ_a`` and
``κ_b`` as the constants they are (``g² ∝ V³``), and forms the lag factors
``e^{p d/V}`` with :func:`complex_exp`.  A speed gives bitwise the same
result alone or in any batch: the elementwise steps are exact roundings or
fixed polynomials, the products with tables shared by every speed take
blocks of :data:`_BLOCK` speeds of one shape (zero rows pad the last), and
the other products are taken per speed.
"""

from __future__ import annotations

import numpy as np

from .tables import _PAIR_J, _PAIR_K, _PAIR_WEIGHT, KernelTables, take_rows

__all__ = [
    "complex_exp",
    "kernel_values",
    "residue_kernel",
    "rowwise_product",
    "shaped_diagonal",
    "shaped_entries",
]


_BLOCK = 8
"""Speeds per product with shared tables: each has this many rows (zeros pad the last)."""

_BATCH = 500
"""Speeds per call of :func:`residue_kernel` in :func:`kernel_values` (work arrays in cache)."""


def rowwise_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` with each row computed the same way whatever the number of rows.

    A matrix-matrix product rounds a row differently (in the last bit)
    depending on how many rows there are and where the row falls in the
    blocks of the BLAS kernels; a stack of row-by-matrix products does not,
    so that a speed gives bitwise the same result alone or in any batch.

    Parameters
    ----------
    a : ndarray, shape (m, k)
    b : ndarray, shape (k, n)

    Returns
    -------
    ndarray, shape (m, n)
    """
    return np.matmul(a[:, None, :], b)[:, 0]


# fdlibm's reduction by pi/2 (e_rem_pio2.c: three 33-bit parts) and its polynomials
# for cos and sin on [-pi/4, pi/4] (k_cos.c, k_sin.c), highest power first
_INV_PIO2 = 6.36619772367581382433e-01
_PIO2 = (1.57079632673412561417e00, 6.07710050630396597660e-11, 2.02226624871116645580e-21)
_COS_SIN = np.array(
    [
        [-1.13596475577881948265e-11, 1.58969099521155010221e-10],
        [2.08757232129817482790e-09, -2.50507602534068634195e-08],
        [-2.75573143513906633035e-07, 2.75573137070700676789e-06],
        [2.48015872894767294178e-05, -1.98412698298579493134e-04],
        [-1.38888888888741095749e-03, 8.33333333332248946124e-03],
        [4.16666666666666019037e-02, -1.66666666666666324348e-01],
    ]
)
_QUADRANT = np.array([1.0, 1.0j, -1.0, -1.0j])  # i^k
_EXACT_REDUCTION = 2.0**19 * np.pi / 2  # |y| up to which k pi/2 is exact in the three parts


def complex_exp(z: np.ndarray) -> np.ndarray:
    """``e^z`` of a complex array, ``e^{Re z} (cos y + i sin y)``, ``y = Im z``.

    The angle is reduced to ``r = y - k pi/2`` in ``[-pi/4, pi/4]``; the
    cosine and sine of r come from fdlibm's polynomials, evaluated together,
    and ``i^k`` restores the quadrant.  Each step is an elementwise array
    operation, so that the array costs about half of :func:`numpy.exp`'s
    element-by-element complex exponential; the result agrees with it to
    about one unit in the last place (``|y| > 2^19 pi/2`` takes
    :func:`numpy.exp` itself).

    Parameters
    ----------
    z : ndarray of complex

    Returns
    -------
    ndarray of complex, shape of z
    """
    y = z.imag
    k = np.rint(y * _INV_PIO2)
    r = y - k * _PIO2[0]
    r -= k * _PIO2[1]
    r -= k * _PIO2[2]
    rr = r * r
    coef = _COS_SIN.reshape(len(_COS_SIN), 2, *(1,) * r.ndim)
    P = rr * coef[0]  # (2, ...): the two polynomials in r², by Horner's rule
    for c in coef[1:]:
        P += c
        P *= rr
    cos, sin = P  # cos r = 1 + r² (-1/2 + r² P_c), sin r = r + r (r² P_s)
    cos -= 0.5
    cos *= rr
    cos += 1.0
    sin *= r
    sin += r
    out = np.empty(z.shape, dtype=complex)
    out.real, out.imag = cos, sin
    out *= _QUADRANT[k.astype(np.int64) & 3] * np.exp(z.real)
    far = np.abs(y) > _EXACT_REDUCTION
    if far.any():
        out[far] = np.exp(z[far])
    return out


def _products(tb: KernelTables, V: np.ndarray, shaping, rows: int) -> tuple[np.ndarray, np.ndarray]:
    """The coefficient rows c and the rows of ``G_j`` at the four points, speed-major.

    Returns
    -------
    C : ndarray, shape (rows, 5, nC + nh)
        Per lag, ``Re c, Im c`` of each complex pole in turn, then c of each
        real pole (the row order of ``T``).
    L : ndarray, shape (rows, 4, nC + nh + n_direct)
        ``κ_q R_q(p)`` at ``s_q = -a, -b, a, b`` (κ per unit ``c2``; 1 at ``a``, ``b``), as
        ``Re, Im`` of each complex pole in turn, then each real pole, then
        ``κ_q`` and ``κ_q s_q`` (the row order of ``tb.R``), so that ``L @ R``
        is ``κ_q G_j(s_q)`` per unit ``c2``.  Rows from ``len(V)`` on are zero.
    """
    c2, Oc, Or = shaping
    n, nC, nd = len(V), tb.n_complex, tb.n_direct
    p = tb.half.T if tb.half.ndim == 2 else tb.half[:, None]  # (nh, n) or (nh, 1)
    nh = p.shape[0]
    s = np.multiply.outer([-Oc, -Or, Oc, Or], V)  # the points -a, -b, a, b
    # κ_a = g² / ((b - a) 2a (a + b)) and κ_b, speed-independent (g² = c2 V³, eq. 25), per
    # unit c2 (κ ∝ c2: A enters linearly, whatever its size), go into R at -a and -b, and out
    # of F(p) F(-p) = g² R(-a) R(-b) R(a) R(b); residue_kernel puts c2 into the pair weights
    kappa = 1.0 / (2 * np.array([Oc * (Or - Oc), Or * (Oc - Or)]) * (Oc + Or))
    g2_k = (c2 / (kappa[0] * kappa[1])) * V**3
    x = (tb.lags[..., 1:3] / V[:, None]).T[:, None]  # (2, 1, n): d1/V, d2/V
    C, L = np.empty((rows, 5, nC + nh)), np.empty((rows, 4, nC + nh + nd))
    C[n:], L[n:] = 0.0, 0.0
    # complex poles as complex numbers, real ones as reals, the speed last
    for q, cols in ((p[:nC], slice(0, 2 * nC)), (p[nC:].real, slice(2 * nC, nC + nh))):
        if not len(q):
            continue
        # R_q(p) = 1 / (s_q - p) = (s_q - Re p + i Im p) / |s_q - p|²
        R = np.empty((4, len(q), n), dtype=q.dtype)
        dr = s[:, None, :] - q.real
        inv = dr * dr
        if q.dtype == complex:
            inv += q.imag * q.imag
        np.divide(1.0, inv, out=inv)
        inv[:2] *= kappa[:, None, None]
        np.multiply(dr, inv, out=R.real)
        if q.dtype == complex:
            np.multiply(inv, q.imag, out=R.imag)
        # c at the lags 0, d1, d2, d1 + d2, 2 d1 + d2 from e^{p d1/V} and e^{p d2/V}
        c = np.empty((5, len(q), n), dtype=q.dtype)
        np.multiply(R[0], R[1], out=c[0])
        c[0] *= R[2]
        c[0] *= R[3]
        c[0] *= g2_k
        E = complex_exp(q * x) if q.dtype == complex else np.exp(q * x)  # (2, k, n)
        np.multiply(c[0], E[0], out=c[1])
        np.multiply(c[0], E[1], out=c[2])
        np.multiply(c[1], E[1], out=c[3])
        np.multiply(c[3], E[0], out=c[4])
        # one transposed copy each into the speed-major rows of the per-speed products
        if q.dtype == complex:
            C[:n, :, cols].view(complex)[...] = c.transpose(2, 0, 1)
            L[:n, :, cols].view(complex)[...] = R.transpose(2, 0, 1)
        else:
            C[:n, :, cols] = c.transpose(2, 0, 1)
            L[:n, :, cols] = R.transpose(2, 0, 1)
    if nd:  # the direct part's 1 and s, times κ at -a and -b
        L[:n, :, -2] = [kappa[0], kappa[1], 1.0, 1.0]
        np.multiply(L[:n, :, -2], s.T, out=L[:n, :, -1])
    return C, L


_WEIGHTS: dict = {}  # the pair weights of the last few (track, geometry) pairs


def _pair_weights(dist: np.ndarray, Oc: float, Or: float) -> np.ndarray:
    """(..., 8, 8): the pair weights ``w e^{-Ω d_jk}`` of -V Ω_c and -V Ω_r, a 4 x 4 block each."""
    key = (Oc, Or, dist.tobytes()) if dist.ndim == 1 else None
    W = _WEIGHTS.get(key)
    if W is None:
        W = np.zeros((*dist.shape[:-1], 8, 8))
        decay = _PAIR_WEIGHT * np.exp(-np.array([[Oc], [Or]]) * dist[..., None, :])
        W[..., _PAIR_J, _PAIR_K] = decay[..., 0, :]
        W[..., 4 + _PAIR_J, 4 + _PAIR_K] = decay[..., 1, :]
        if key is not None:
            if len(_WEIGHTS) >= 64:
                _WEIGHTS.clear()
            W.flags.writeable = False
            _WEIGHTS[key] = W
    return W


def residue_kernel(tb: KernelTables, V: np.ndarray, shaping, T: np.ndarray):
    """The two parts of the batched residue form at one chunk of speeds.

    Parameters
    ----------
    tb : KernelTables
        The fixed poles' data, shared or one set per speed (leading axis);
        the columns of ``tb.R`` are the outputs asked for, per axle.
    V : ndarray, shape (n,)
        Speeds, m/s, none near a fixed pole (the callers' fallback rule).
    shaping : tuple of float
        ``(A Ω_c², Ω_c, Ω_r)`` of the track (:func:`railss.track.excitation.shaping_factor`).
    T : ndarray, shape ([n,] 5 (nC + nh), k)
        The fixed poles' table in the row order of the coefficients (per lag,
        ``Re T, -Im T`` of each complex pole in turn, then the real poles),
        or any fixed linear map of its columns.

    Returns
    -------
    fixed : ndarray, shape (n, k)
        The fixed poles' part, ``c @ T``.
    left, right : ndarray, shape (n, 8, mo)
        ``(κ / c2) G_j(-s)`` and ``c2 Σ_k w_jk e^{-Ω d_jk} G_k(s)`` at ``s = a``
        (rows 0-3, axles j) and ``s = b`` (rows 4-7), for each output, with
        ``c2 = A Ω_c²`` of ``shaping`` (κ ∝ c2: A enters once, whatever its
        size): the shaping poles' part is ``S = leftᵀ right``
        (:func:`shaped_entries`, :func:`shaped_diagonal`).
    """
    _, Oc, Or = shaping
    n = len(V)
    if tb.half.ndim == 1:  # shared tables: products over blocks of _BLOCK speeds
        m = -(-n // _BLOCK) * _BLOCK
        C, L = _products(tb, V, shaping, m)
        fixed = np.matmul(C.reshape(m // _BLOCK, _BLOCK, -1), T).reshape(m, -1)[:n]
        G = np.matmul(L.reshape(m // _BLOCK, 4 * _BLOCK, -1), tb.R).reshape(m, 4, -1)[:n]
    else:  # a vehicle per speed: its own tables
        C, L = _products(tb, V, shaping, n)
        fixed = np.matmul(C.reshape(n, 1, -1), T)[:, 0]
        G = np.matmul(L, tb.R)
    # G: κ G_j at -a, -b (κ per unit c2), then G_j at a, b; c2 goes with the pair weights
    mo = G.shape[-1] // 4
    right = np.matmul(_pair_weights(tb.dist, Oc, Or) * shaping[0], G[:, 2:].reshape(n, 8, mo))
    return fixed, G[:, :2].reshape(n, 8, mo), right


def shaped_entries(left: np.ndarray, right: np.ndarray, rows, cols) -> np.ndarray:
    """The shaping poles' part ``S[i, j] + S[j, i]`` at the entries (rows, cols).

    Parameters
    ----------
    left, right : ndarray, shape (n, 8, mo)
        From :func:`residue_kernel`.
    rows, cols : ndarray of int
        Output indices of each entry.

    Returns
    -------
    ndarray, shape (n, len(rows))
    """
    S = np.matmul(np.swapaxes(left, 1, 2), right)
    out = S[:, rows, cols]
    out += S[:, cols, rows]
    return out


def shaped_diagonal(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """The shaping poles' part ``2 S[u, u]`` of every output u (a variance).

    Parameters
    ----------
    left, right : ndarray, shape (n, 8, mo)
        From :func:`residue_kernel`.

    Returns
    -------
    ndarray, shape (n, mo)
    """
    out = (left * right).sum(axis=1)
    out *= 2.0
    return out


def kernel_values(tb: KernelTables, V: np.ndarray, shaping, T: np.ndarray, entries=None):
    """Both parts of the batched residue form at every speed, in chunks of :data:`_BATCH`.

    Parameters
    ----------
    tb : KernelTables
        As for :func:`residue_kernel`; tables with a leading axis have one row per speed.
    V : ndarray, shape (n,)
        Speeds, m/s, none near a fixed pole.
    shaping : tuple of float
        As for :func:`residue_kernel`.
    T : ndarray, shape ([n,] 5 (nC + nh), k)
        As for :func:`residue_kernel`, one per speed when it has three axes.
    entries : (rows, cols) of ndarray of int, optional
        The outputs of each of the k values, for :func:`shaped_entries`; None for
        the variance of each output (:func:`shaped_diagonal`, k = mo).

    Returns
    -------
    ndarray, shape (n, k)
        ``fixed`` plus the shaping poles' part at each speed.
    """
    out = [np.empty((0, T.shape[-1]))]
    for i in range(0, len(V), _BATCH):
        part = slice(i, i + _BATCH)
        kt = take_rows(tb, part) if tb.half.ndim == 2 else tb
        fixed, left, right = residue_kernel(kt, V[part], shaping, T[part] if T.ndim == 3 else T)
        if entries is None:
            fixed += shaped_diagonal(left, right)
        else:
            fixed += shaped_entries(left, right, *entries)
        out.append(fixed)
    return out[-1] if len(out) == 2 else np.concatenate(out)
