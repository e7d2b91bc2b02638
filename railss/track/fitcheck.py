"""Whether a fit of eq. (23) to a measured track can be trusted: its bounds and its scatter.

The least-squares fit of :func:`railss.track.estimate.fit_ore_b176` searches
``ln A, ln Ω_c, ln Ω_r`` in a box (:data:`FIT_BOUNDS`).  A fit is **flagged**
(``ok = False``, with the reason) when

* a parameter ends at a bound of the box (within :data:`BOUND_RTOL` in its
  log; the corners are ordered after the fit, Ω_r < Ω_c, so either corner is
  judged by both corners' bounds), except Ω_r at a lower bound: that is the
  documented "not resolved" case of a record too short to show its lower corner (A and Ω_c stay
  determined); A at its upper bound means a record far rougher than any
  railway track in metres (a record in millimetres, or scaled), A at its
  lower bound or a corner at its upper bound one that eq. (23) does not
  describe in the band (a pure sine, a record too coarsely sampled);
* a corner lies above :data:`ABOVE_BAND` times the top of the fitted band
  (the mirror of the Ω_r rule: the record does not show it, and the fitted
  N_MV would extrapolate it; white noise fits with both corners there);
* or the residual is large: the r.m.s. scatter of ``ln S`` about the fit
  exceeds :data:`SCATTER_LIMIT` times the scatter of a Gaussian record's
  Welch estimate, ``sqrt(ψ'(ν/2))`` for ν degrees of freedom.

The measured and the Gaussian scatter are reported side by side in any case:
a record less scattered than Gaussian (a sum of cosines of fixed amplitude)
has a measured scatter below the Gaussian one, and its A is then biased
upward (up to about 3 %) by the Gaussian log-χ² correction of the fit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ABOVE_BAND", "BOUND_RTOL", "FIT_BOUNDS", "SCATTER_LIMIT", "FitCheck", "check_fit"]

FIT_BOUNDS = {"A": (1e-30, 1.0), "Omega_c": (1e-3, 1e2), "Omega_r": (1e-4, 1e1)}
"""The box the fit searches, rad·m for A and rad/m for the corners."""

BOUND_RTOL = 1e-6
"""How close (relative) to a bound a fitted value counts as ending at it."""

ABOVE_BAND = 3.0
"""A corner above this factor times the top of the fitted band is not resolved by the record."""

SCATTER_LIMIT = 2.0
"""Largest ratio of the measured r.m.s. scatter of ln S about the fit to the Gaussian one."""


@dataclass(frozen=True)
class FitCheck:
    """The verdict on one fit of eq. (23).

    Parameters
    ----------
    ok : bool
        Whether the fit can be used.
    reason : str or None
        Why not (None when ok).
    bounds : tuple of (str, str, float)
        Every parameter that ended at a bound: name, ``"lower"`` or
        ``"upper"``, and the bound.
    scatter : float
        The measured r.m.s. scatter of ``ln S`` about the fit over the band.
    scatter_gaussian : float
        That of a Gaussian record's Welch estimate, ``sqrt(ψ'(ν/2))``.
    """

    ok: bool
    reason: str | None
    bounds: tuple[tuple[str, str, float], ...]
    scatter: float
    scatter_gaussian: float

    def to_dict(self) -> dict[str, object]:
        """JSON-ready: ``ok``, ``reason``, ``at_bound`` and ``scatter``.

        Returns
        -------
        dict
            Plain values.
        """
        return {
            "ok": self.ok,
            "reason": self.reason,
            "at_bound": [{"parameter": p, "bound": b, "value": v} for p, b, v in self.bounds],
            "scatter": {"measured": self.scatter, "gaussian": self.scatter_gaussian},
        }

    def line(self) -> str:
        """One line: the scatter and, for a flagged fit, why.

        Returns
        -------
        str
        """
        text = (
            f"scatter of ln S about the fit: {self.scatter:.3g} measured, "
            f"{self.scatter_gaussian:.3g} for a Gaussian record"
        )
        return text if self.ok else f"fit NOT usable: {self.reason}; {text}"


_WHY = {
    ("A", "upper"): "far rougher than a railway track in metres (a record in millimetres?)",
    ("A", "lower"): "no level that eq. (23) describes in the band (a pure tone?)",
    ("Omega_c", "upper"): "no upper corner in the band (a record too coarsely sampled?)",
    ("Omega_c", "lower"): "a corner below the band",
    ("Omega_r", "upper"): "a lower corner above the band",
}


def check_fit(
    parameters: dict[str, float],
    residuals: np.ndarray,
    scatter_gaussian: float,
    band_top: float = math.inf,
) -> FitCheck:
    """Judge a fit by its bounds and its residuals (rules in the module docstring).

    Parameters
    ----------
    parameters : dict
        The fitted ``A``, ``Omega_c``, ``Omega_r``.
    residuals : ndarray
        ``ln S_i - b - ln S(Ω_i)`` over the band (b the log-χ² bias).
    scatter_gaussian : float
        ``sqrt(ψ'(ν/2))``.
    band_top : float
        The highest wave number fitted, rad/m.

    Returns
    -------
    FitCheck
    """
    at = []
    corners = (FIT_BOUNDS["Omega_c"], FIT_BOUNDS["Omega_r"])  # the fit orders the corners
    for name, value in parameters.items():
        lows, highs = ((FIT_BOUNDS["A"][0],), (FIT_BOUNDS["A"][1],))
        if name != "A":
            lows, highs = tuple(c[0] for c in corners), tuple(c[1] for c in corners)
        for side, bounds in (("lower", lows), ("upper", highs)):
            for bound in bounds:
                near = abs(math.log(value / bound)) <= BOUND_RTOL * max(1.0, abs(math.log(bound)))
                if near and (name, side) != ("Omega_r", "lower"):
                    at.append((name, side, bound))
    n = len(residuals)
    scatter = float(np.sqrt(np.sum(residuals**2) / max(n - 3, 1)))
    reasons = [f"{p} = {b:g} at its {s} bound: {_WHY[p, s]}" for p, s, b in at]
    if scatter > SCATTER_LIMIT * scatter_gaussian:
        reasons.append(
            f"large residual: ln S scatters by {scatter:.3g} about the fit, more than "
            f"{SCATTER_LIMIT:g} times a Gaussian record's {scatter_gaussian:.3g} "
            "(eq. (23) does not describe this record)"
        )
    for name in ("Omega_c", "Omega_r"):
        value = parameters[name]
        if value > ABOVE_BAND * band_top and not any(p == name for p, _, _ in at):
            reasons.append(
                f"{name} = {value:.4g} rad/m lies above {ABOVE_BAND:g} times the band's top "
                f"{band_top:.4g} rad/m: a corner the record does not show (not resolved)"
            )
    reason = "; ".join(reasons) if reasons else None
    return FitCheck(not reasons, reason, tuple(at), scatter, float(scatter_gaussian))
