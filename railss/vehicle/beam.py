"""Free-free Euler-Bernoulli beam modes of the carbody (eqs. 2-5, 19-20).

Internal coordinate: ``xi`` is measured from the **rear** end of the carbody,
``0 <= xi <= L``, which is the coordinate of the paper's eqs. (1)-(2) with the
carbody pitch ``theta_c`` positive nose-up.  Public positions are measured from
the front end (``x = L - xi``); the conversion is done by the callers in
:mod:`railss.model.eom`.

The eigenfunctions keep the paper's normalization of eq. (2), so that the modal
masses of eq. (5) reproduce Table 1.  The hyperbolic terms are evaluated in an
exponential form that stays accurate for any number of modes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np

__all__ = ["BeamModes", "beam_modes", "free_free_roots"]

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(160)


@lru_cache(maxsize=16)
def free_free_roots(n_bending: int) -> tuple[float, ...]:
    """The first ``n_bending`` non-zero roots beta_n L of eq. (4).

    ``cos(beta L) cosh(beta L) = 1`` is solved in the equivalent, well-scaled
    form ``cos(x) - 1/cosh(x) = 0``; the n-th root lies within (n π, (n+1) π)
    next to (n + 1/2) π.

    Returns
    -------
    tuple of float
        4.730041, 7.853205, 10.995608, ...
    """
    if int(n_bending) != n_bending or n_bending < 0:
        raise ValueError(f"n_bending = {n_bending!r}: must be a whole number >= 0")

    return tuple(_root((n + 0.5) * math.pi) for n in range(1, int(n_bending) + 1))


def _root(x: float) -> float:
    """Newton's method on ``cos(x) - 1/cosh(x)`` from ``x = (n + 1/2) π``.

    The root lies within 0.02 of the start for every n >= 1 (the correction
    decays like ``2 e^{-x}``), where the function is monotonic, so Newton
    converges quadratically; it stops when the step is below the rounding of x.
    """
    for _ in range(50):
        sech = 1.0 / math.cosh(x)
        step = (math.cos(x) - sech) / (-math.sin(x) + sech * math.tanh(x))
        x -= step
        if abs(step) <= 4 * math.ulp(x):
            return x
    raise ArithmeticError(f"no convergence for the beam root near {x}")  # pragma: no cover


@dataclass(frozen=True)
class BeamModes:
    """The first bending modes X_n of a free-free uniform beam of length L (eq. 2).

    Parameters
    ----------
    L : float
        Beam length, m.
    n_bending : int
        Number of bending modes; the paper uses 2 (its modes n = 2, 3).

    Notes
    -----
    Mode k (0-based) is the paper's mode n = k + 2: even k are symmetric about
    the centre, odd k antisymmetric.
    """

    L: float
    n_bending: int = 2
    _memo: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @cached_property
    def beta(self) -> np.ndarray:
        """Wave numbers beta_n = (beta_n L)/L, 1/m (eqs. 3-4)."""
        return np.asarray(free_free_roots(self.n_bending)) / self.L

    @cached_property
    def _coef(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        bl = self.beta * self.L
        den = np.cos(bl) - np.cosh(bl)
        r = -(np.sin(bl) - np.sinh(bl)) / den  # eq. (2): X = sin+sinh + r (cos+cosh)
        # 1 + r without cancellation: (cos - sin - e^{-bL}) / (cos - cosh)
        one_plus_r = (np.cos(bl) - np.sin(bl) - np.exp(-bl)) / den
        return r, one_plus_r, 1.0 - r

    def shape(self, xi: np.ndarray | float, derivative: int = 0) -> np.ndarray:
        """Eigenfunctions X_n(xi) of eq. (2), or their derivatives.

        Parameters
        ----------
        xi : array_like
            Position from the rear end, m.
        derivative : {0, 1, 2, 3}
            Order of the derivative d/dxi.

        Returns
        -------
        ndarray, shape ``(n_bending, *np.shape(xi))``
            Read-only for a few points (the suspension pivots), which are
            computed once per (L, n_bending) and kept.
        """
        xi = np.asarray(xi, dtype=float)
        if xi.size <= 4:
            key = (xi.tobytes(), xi.shape, derivative)
            out = self._memo.get(key)
            if out is None:
                out = self._shape(xi, derivative)
                out.setflags(write=False)
                if len(self._memo) < 256:
                    self._memo[key] = out
            return out
        return self._shape(xi, derivative)

    def _shape(self, xi: np.ndarray, derivative: int) -> np.ndarray:
        r, a, b = (c.reshape((-1,) + (1,) * xi.ndim) for c in self._coef)
        beta = self.beta.reshape((-1,) + (1,) * xi.ndim)
        u = beta * xi
        # sinh u + r cosh u = (a e^u - b e^-u)/2 and cosh u + r sinh u = (a e^u + b e^-u)/2,
        # with a e^u evaluated as a e^{u - bL} e^{bL}: a ~ e^{-bL}, so no overflow or cancellation.
        bl = beta * self.L
        grow = a * np.exp(bl) * np.exp(u - bl)
        decay = b * np.exp(-u)
        sh = (grow - decay) / 2
        ch = (grow + decay) / 2
        s, c = np.sin(u), np.cos(u)
        if derivative == 0:
            out = s + r * c + sh
        elif derivative == 1:
            out = c - r * s + ch
        elif derivative == 2:
            out = -s - r * c + sh
        elif derivative == 3:
            out = -c + r * s + ch
        else:
            raise ValueError(f"derivative = {derivative!r}: must be 0, 1, 2 or 3")
        return out * beta**derivative

    def shapes(self, xi: np.ndarray, upto: int = 2) -> np.ndarray:
        """X_n(xi) and its derivatives of orders 1 to ``upto`` in one evaluation.

        The same values as :meth:`shape` for each order, with the
        trigonometric and exponential terms computed once.

        Parameters
        ----------
        xi : array_like
            Position from the rear end, m.
        upto : {0, 1, 2, 3}
            Highest order of the derivative d/dxi.

        Returns
        -------
        ndarray, shape ``(upto + 1, n_bending, *np.shape(xi))``
            Entry ``d`` holds the ``d``-th derivative.
        """
        if upto not in (0, 1, 2, 3):
            raise ValueError(f"upto = {upto!r}: must be 0, 1, 2 or 3")
        xi = np.asarray(xi, dtype=float)
        r, a, b = (c.reshape((-1,) + (1,) * xi.ndim) for c in self._coef)
        beta = self.beta.reshape((-1,) + (1,) * xi.ndim)
        u = beta * xi
        bl = beta * self.L
        grow = a * np.exp(bl) * np.exp(u - bl)  # as in shape(): no overflow or cancellation
        decay = b * np.exp(-u)
        sh, ch = (grow - decay) / 2, (grow + decay) / 2
        s, c = np.sin(u), np.cos(u)
        trig = (s + r * c, c - r * s)  # the derivatives of s + r c cycle with period 4
        out = np.empty((upto + 1, *u.shape))
        scale = np.ones_like(beta)
        for d in range(upto + 1):
            sign = 1.0 if d % 4 < 2 else -1.0
            out[d] = (sign * trig[d % 2] + (sh if d % 2 == 0 else ch)) * scale
            scale = scale * beta
        return out

    def _integral(self, f: np.ndarray) -> np.ndarray:
        return (f @ _GL_WEIGHTS) * (self.L / 2)

    @cached_property
    def _nodes(self) -> np.ndarray:
        return (self.L / 2) * (_GL_NODES + 1.0)

    @cached_property
    def modal_mass(self) -> np.ndarray:
        """∫_0^L X_n² dxi, m (eq. 5 divided by rho_c)."""
        return self._integral(self.shape(self._nodes) ** 2)

    @cached_property
    def modal_curvature(self) -> np.ndarray:
        """∫_0^L (X_n'')² dxi, 1/m³ (eq. 5 divided by EI)."""
        return self._integral(self.shape(self._nodes, 2) ** 2)

    def integral(self, weight: str = "1") -> np.ndarray:
        """∫ X_n dxi (``weight="1"``) or ∫ (xi - L/2) X_n dxi (``weight="x"``).

        Both vanish: the bending modes are orthogonal to the rigid bounce and
        pitch modes.  Used by the tests.

        Parameters
        ----------
        weight : {'1', 'x'}
            The weight of the integral.

        Returns
        -------
        ndarray, shape (n_bending,)
        """
        w = np.ones_like(self._nodes) if weight == "1" else self._nodes - self.L / 2
        return self._integral(self.shape(self._nodes) * w)

    def gram(self) -> np.ndarray:
        """∫ X_m X_n dxi for all pairs of modes.

        Returns
        -------
        ndarray, shape (n_bending, n_bending)
            Diagonal when the modes are orthogonal.
        """
        X = self.shape(self._nodes)
        return (X * _GL_WEIGHTS) @ X.T * (self.L / 2)


@lru_cache(maxsize=64)
def beam_modes(L: float, n_bending: int = 2) -> BeamModes:
    """Cached :class:`BeamModes` for a carbody of length ``L``."""
    return BeamModes(float(L), int(n_bending))
