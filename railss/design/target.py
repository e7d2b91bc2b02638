r"""The force weight ρ of an LQG design for a force budget: Newton-Kleinman and a secant on log ρ.

Only the regulator depends on ρ.  With the design plant built once at
``ρ = 1`` (:func:`railss.design.pade.design_plant_matrices`), the weights of the
regulator's cost ``∫ xᵀQx + 2xᵀNu + uᵀR(ρ)u`` are ``Q = C_zᵀC_z``,
``N = C_zᵀD_z`` (the weighted accelerations) and ``R(ρ) = D_zᵀD_z + ρ²I``.
The Riccati equation of each new ρ is solved by Newton-Kleinman from the
gain of the previous ρ (stabilising whatever ρ: it is an LQR gain of the same
plant): each step is one Lyapunov solve,

.. math::  (A - BK_i)^T P + P (A - BK_i) + Q - N K_i - K_i^T N^T + K_i^T R K_i = 0,
           \qquad K_{i+1} = R^{-1}(B^T P + N^T),

and converges quadratically.  The exact r.m.s. force of the busier actuator
(:func:`railss.comfort` with ``controller=``, axle delays exact) falls with ρ
nearly as a power, so a secant on ``(log ρ, log F)``, safeguarded by the
bracket it builds, meets the budget in a few designs; the estimator does not
depend on ρ and is designed once.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import scipy.linalg

from ..errors import InputError

__all__ = [
    "REACH_MARGIN",
    "RHO_MAX",
    "RHO_MIN",
    "Regulator",
    "bounded_search",
    "check_weight",
    "reachable_forces",
    "solve_force_target",
    "solve_with_proxy",
    "target_error",
]

RHO_MIN, RHO_MAX = 1e-8, 1.0
"""The force weights ρ a design takes, (m/s²)/N: outside them the regulator's
Riccati equation is too ill conditioned to solve (Table 1 at 250 km/h: from
about 3.5e5 N r.m.s. at ρ = 1e-8 down to 2e-4 N at ρ = 1: a lighter design
is no design)."""


def check_weight(rho: float) -> None:
    """Refuse a force weight outside ``[RHO_MIN, RHO_MAX]``, naming ``force_weight``.

    Parameters
    ----------
    rho : float
        The force weight, (m/s²)/N.

    Raises
    ------
    InputError
        Outside the range.
    """
    if not RHO_MIN <= rho <= RHO_MAX:
        raise InputError(
            "force_weight",
            rho,
            f"must be from {RHO_MIN:g} to {RHO_MAX:g} (m/s²)/N: outside it the regulator's "
            "Riccati equation is too ill conditioned to solve",
        )


REACH_MARGIN = 2.0
"""A target is refused before the search when it lies outside the design plant's
predicted forces at the ends of ``[RHO_MIN, RHO_MAX]`` by more than this factor."""


def reachable_forces(proxy) -> tuple[float, float]:
    """The r.m.s. forces the design plant predicts at the ends of ``[RHO_MIN, RHO_MAX]``.

    Parameters
    ----------
    proxy : callable
        ``proxy(log_rho) -> force``: the design plant's prediction of the full
        controller's force (one Lyapunov solve), as in :func:`solve_with_proxy`.

    Returns
    -------
    f_lo, f_hi : float
        At ``RHO_MAX`` (the lightest design) and at ``RHO_MIN`` (the heaviest), N;
        0 and ``inf`` where the design plant gives no finite prediction.
    """
    out = []
    for rho, default in ((RHO_MAX, 0.0), (RHO_MIN, math.inf)):
        try:
            with warnings.catch_warnings():  # a near-marginal state of the design plant: the
                warnings.simplefilter("ignore", RuntimeWarning)  # estimate is coarse anyway
                f = proxy(math.log(rho))
        except (np.linalg.LinAlgError, ValueError):
            f = default  # no prediction at this end: no bound on its side
        out.append(f if math.isfinite(f) and f > 0 else default)
    return out[0], out[1]


def target_error(target: float, forces: tuple[float, float]) -> InputError:
    """The refusal of an unreachable ``force_rms_target``, with the reachable range.

    Parameters
    ----------
    target : float
        The budget, N.
    forces : tuple of float
        The range of :func:`reachable_forces`, N.

    Returns
    -------
    InputError
    """
    f_lo, f_hi = forces
    return InputError(
        "force_rms_target",
        target,
        f"cannot be reached by this design: with force_weight from {RHO_MIN:g} to "
        f"{RHO_MAX:g} (m/s²)/N the busier actuator's r.m.s. force ranges from about "
        f"{f_lo:.3g} N to {f_hi:.3g} N (the design plant's prediction; heavier designs may be "
        "unstable with the true delays)",
    )


def bounded_search(exact, proxy, target: float, rho: float, *, use_proxy: bool):
    """The design of ``force_rms_target`` with ρ in ``[RHO_MIN, RHO_MAX]``, or a refusal.

    The design plant's forces at the ends of the range (two Lyapunov
    solves, :func:`reachable_forces`) bound the search: a target outside them
    by more than :data:`REACH_MARGIN` is refused at once, with the range; a
    search that reaches an end of the range with the force still on the wrong
    side of the target, or that fails, is refused with the same range.

    Parameters
    ----------
    exact : callable
        The designs searched, as :func:`solve_force_target` (ρ clamped to the range).
    proxy : callable
        As :func:`solve_with_proxy`.
    target : float
        The budget, N.
    rho : float
        The first guess of ρ.
    use_proxy : bool
        Search by :func:`solve_with_proxy` (few exact designs) rather than
        :func:`solve_force_target`.

    Returns
    -------
    As :func:`solve_force_target`.
    """
    forces = reachable_forces(proxy)
    if not forces[0] / REACH_MARGIN <= target <= forces[1] * REACH_MARGIN:
        raise target_error(target, forces)
    rho = min(max(rho, RHO_MIN), RHO_MAX)
    lo, hi = math.log(RHO_MIN), math.log(RHO_MAX)

    def guarded(x):  # at an end of the range on the wrong side of the target: unreachable
        K, f = exact(x)
        if (x <= lo and math.isfinite(f) and f < 0.95 * target) or (x >= hi and f > target):
            raise target_error(target, forces)
        return K, f

    try:
        if use_proxy:
            return solve_with_proxy(guarded, proxy, target, math.log(rho))
        return solve_force_target(guarded, target, math.log(rho))
    except InputError as exc:
        if exc.name != "force_rms_target":
            raise
        raise target_error(target, forces) from None


class Regulator:
    """LQR gains of one design plant for any force weight ρ, warm-started.

    Parameters
    ----------
    A, Bu : ndarray
        The design plant's dynamics and force (command) inputs.
    Cz, Dz : ndarray
        The weighted-acceleration rows of its performance output.
    """

    def __init__(self, A, Bu, Cz, Dz) -> None:
        self.A, self.B = A, Bu
        self.Q = Cz.T @ Cz
        self.N = Cz.T @ Dz
        self.R0 = Dz.T @ Dz
        self.K: np.ndarray | None = None
        self.n_lyap = 0

    def gain(self, rho: float, *, tol: float = 1e-7, max_steps: int = 20) -> np.ndarray:
        """The LQR gain ``K`` of ``u = -K x`` at this ρ.

        Parameters
        ----------
        rho : float
            Force weight, (m/s²)/N.
        tol : float
            Relative change of K at which Newton-Kleinman stops.
        max_steps : int
            Newton steps before falling back to the direct Riccati solver.

        Returns
        -------
        ndarray
        """
        R = self.R0 + rho**2 * np.eye(self.B.shape[1])
        if self.K is None:
            P = scipy.linalg.solve_continuous_are(self.A, self.B, self.Q, R, s=self.N)
            self.K = np.linalg.solve(R, self.B.T @ P + self.N.T)
            return self.K
        K, last = self.K, math.inf
        for _ in range(max_steps):
            Acl = self.A - self.B @ K
            W = self.Q - self.N @ K - K.T @ self.N.T + K.T @ R @ K
            P = scipy.linalg.solve_continuous_lyapunov(Acl.T, -0.5 * (W + W.T))
            self.n_lyap += 1
            K_new = np.linalg.solve(R, self.B.T @ P + self.N.T)
            step = np.linalg.norm(K_new - K) / max(np.linalg.norm(K_new), 1e-300)
            K = K_new
            if step < tol or (step < 1e-7 and step >= last):  # converged to rounding
                break
            last = step
        else:  # pragma: no cover - Newton-Kleinman converges in a handful of steps
            P = scipy.linalg.solve_continuous_are(self.A, self.B, self.Q, R, s=self.N)
            K = np.linalg.solve(R, self.B.T @ P + self.N.T)
        self.K = K
        return K


def solve_force_target(design, target: float, log_rho: float, *, rtol: float = 1e-2):
    """The design whose busier actuator uses ``target`` r.m.s., by a safeguarded secant.

    Parameters
    ----------
    design : callable
        ``design(log_rho) -> (controller, force)``: the controller at ρ and
        the exact r.m.s. force of its busier actuator, N (``inf`` when the
        exact closed loop is unstable: ρ too small for the true delays).
    target : float
        The budget, N.
    log_rho : float
        The first guess of log ρ.
    rtol : float
        Relative tolerance on the force, one-sided: the design is accepted
        with ``(1 - rtol) target <= force <= target`` (the secant aims at the
        middle of that band).

    Returns
    -------
    controller
        The last design.
    log_rho : float
        Its log ρ (a warm start for the next speed).
    n_designs : int
        Designs made.

    Raises
    ------
    InputError
        Named ``force_rms_target`` when no ρ within 40 e-folds meets it.
    """
    aim = target * (1 - rtol / 2)
    tol = -math.log1p(-rtol / 2)
    lo = hi = None  # (log rho, g): the largest log rho with too much force, the least with less
    x, slope, start, n = log_rho, 0.8, log_rho, 0  # force ~ rho^-0.8 at first
    prev = best = None
    history: list = []
    while True:
        K, f = design(x)
        n += 1
        g = math.log(f / aim) if math.isfinite(f) else math.inf  # inf: unstable, rho too small
        if abs(g) <= tol:
            return K, x, n
        if f <= target and (best is None or f > best[1]):
            best = (K, f, x)
        if n >= 20 and best is not None and best[1] >= 0.95 * target:
            return best[0], best[2], n  # the force is not smooth here (near instability)
        if g > 0:
            lo = (x, g) if lo is None or x > lo[0] else lo
        else:
            hi = (x, g) if hi is None or x < hi[0] else hi
        if not math.isfinite(g):
            x_new = 0.5 * (lo[0] + hi[0]) if hi is not None else x + 2.0
        else:
            x_new = x + max(-4.0, min(4.0, g / slope))
            pts = [p for p in history[-2:] if math.isfinite(p[1])] + [(x, g)]
            if len(pts) == 3 and len({p[1] for p in pts}) == 3:  # inverse quadratic
                (x0, g0), (x1, g1), (x2, g2) = pts
                x_new = (x0 * g1 * g2 / ((g0 - g1) * (g0 - g2))
                         + x1 * g0 * g2 / ((g1 - g0) * (g1 - g2))
                         + x2 * g0 * g1 / ((g2 - g0) * (g2 - g1)))  # fmt: skip
                if not abs(x_new - x) <= 2 * abs(g / slope) + 1e-12:
                    x_new = x + max(-4.0, min(4.0, g / slope))
            if (
                lo is not None
                and hi is not None
                and not min(lo[0], hi[0]) < x_new < max(lo[0], hi[0])
            ):
                x_new = 0.5 * (lo[0] + hi[0])
        if abs(x_new - start) > 40 or n >= 60:
            raise InputError("force_rms_target", target, "cannot be reached by this design")
        finite = prev is not None and math.isfinite(g) and math.isfinite(prev[1])
        if finite and prev[1] != g and prev[0] != x:
            slope = min(max((prev[1] - g) / (x - prev[0]), 0.05), 5.0)
        prev = (x, g)
        history.append(prev)
        x = x_new


def solve_with_proxy(exact, proxy, target: float, log_rho: float, *, rtol: float = 1e-2,
                     max_exact: int = 10):  # fmt: skip
    """The budget's design with few exact evaluations: a cheap proxy of the force between them.

    Each exact design (controller, reduced, and its exact force) gives the
    ratio ``c = F_exact / F_proxy`` at its ρ; the next ρ solves
    ``c F_proxy(ρ) = target`` by :func:`solve_force_target` on the proxy alone
    (a Lyapunov solve of the design plant per step, no closed loop), and so on
    until the exact force lies in the band ``[(1 - rtol) target, target]``.

    Parameters
    ----------
    exact : callable
        ``exact(log_rho) -> (controller, force)`` (``inf`` when unstable).
    proxy : callable
        ``proxy(log_rho) -> force``, smooth in ρ.
    target : float
        The budget, N.
    log_rho : float
        The first guess.
    rtol : float
        The band's relative width.
    max_exact : int
        Exact designs before giving up.

    Returns
    -------
    controller, log_rho : as :func:`solve_force_target`
    n_designs : int
        Exact designs made.

    Raises
    ------
    InputError
        Named ``force_rms_target`` when the budget is not met.
    """
    aim = target * (1 - rtol / 2)
    x, n, best = log_rho, 0, None
    while True:
        K, f = exact(x)
        n += 1
        if (1 - rtol) * target <= f <= target:
            return K, x, n
        if f <= target and (best is None or f > best[1]):
            best = (K, f, x)
        if n >= max_exact or abs(x - log_rho) > 40:
            if best is not None and best[1] >= 0.95 * target:
                return best[0], best[2], n
            raise InputError("force_rms_target", target, "cannot be reached by this design")
        if not math.isfinite(f):  # unstable with the exact delays: more force weight
            x += 0.5
            continue
        c = f / proxy(x)
        _, x, _ = solve_force_target(lambda s, c=c: (None, c * proxy(s)), aim, x, rtol=1e-3)
