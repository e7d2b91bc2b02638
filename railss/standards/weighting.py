"""Frequency weightings of vertical acceleration for ride comfort (eqs. 27-28 and others).

Each weighting comes in two forms: its magnitude ``|W(j 2π f)|`` written as
the standard writes it (:func:`wab_magnitude`), and a realization as a
cascade of well-scaled first- and second-order sections
(:func:`wab_response`, :func:`wab_abcd`, :func:`wab_system`, and the
partial fractions :func:`wab_poles_residues` of the residue-form covariance).
The tests check one form against the other to 1e-12.  The constants of each
standard, with their sources, live in :mod:`railss.standards`:

``"en12299"`` (default)
    EN 12299 Wa·Wb, :mod:`railss.standards.en12299`.
``"iso2631-4"`` (alias ``"iso2631"``)
    the Wb of ISO 2631-4 and ISO 8041, :mod:`railss.standards.iso2631`.
``"iso2631-1"``
    the Wk of ISO 2631-1 (vertical, seated), :mod:`railss.standards.iso2631`.
``"sperling"``
    the DB ride-comfort weighting B_z, :mod:`railss.standards.sperling`.

Numerics
--------
A weighting is never multiplied out into one polynomial: the companion form
of the 8th-order Wa·Wb has coefficients of order 1e13 and spoils Lyapunov
solves.  Responses are computed section by section, and the state-space
realization is a series cascade of sections whose states are scaled by the
section's natural frequency, so every matrix entry is O(ω).
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:
    import control as ct

from ..errors import InputError
from ..standards import en12299, iso2631, sperling

__all__ = [
    "ALIASES",
    "STANDARDS",
    "check_standard",
    "wab_abcd",
    "wab_magnitude",
    "wab_poles_residues",
    "wab_response",
    "wab_system",
]

STANDARDS = ("en12299", "iso2631-4", "iso2631-1", "sperling")
"""Names of the available weightings; ``"en12299"`` is the default."""

ALIASES = {"iso2631": "iso2631-4"}
"""Other accepted names, and the weighting each stands for."""


class _Constants(NamedTuple):
    """Constants of eqs. (27)-(28), in the paper's notation (K as in eq. 27)."""

    f1: float
    f2: float
    Q1: float
    f3: float
    f4: float
    Q2: float
    f5: float
    Q3: float
    f6: float
    Q4: float
    K: float


_CONSTANTS = {
    "en12299": _Constants(*en12299.WAB),
    "iso2631-4": _Constants(*iso2631.WB),
    "iso2631-1": _Constants(*iso2631.WK),
}


def check_standard(name: object) -> str:
    """Validate the name of a weighting.

    Parameters
    ----------
    name : str
        One of :data:`STANDARDS` or :data:`ALIASES` (case-insensitive).

    Returns
    -------
    str
        The name in lower case, one of :data:`STANDARDS` (an alias is
        replaced by the weighting it stands for).

    Raises
    ------
    InputError
        If `name` is not one of :data:`STANDARDS` or :data:`ALIASES`.
    """
    key = name.lower() if isinstance(name, str) else None
    key = ALIASES.get(key, key)
    if key not in STANDARDS:
        aliases = ", ".join(f"{a} = {b}" for a, b in ALIASES.items())
        raise InputError("weighting", name, f"must be one of {', '.join(STANDARDS)} ({aliases})")
    return key


class _Section(NamedTuple):
    """A second-order section ``(b2 s² + b1 s + b0) / (s² + (ω/Q) s + ω²)``."""

    w: float
    Q: float
    b2: float
    b1: float
    b0: float


class _Section1(NamedTuple):
    """A first-order section ``(b1 s + b0) / (s + a)``."""

    a: float
    b1: float
    b0: float


def _wab_sections(c: _Constants) -> tuple[tuple[_Section, ...], float]:
    """The four sections of Wa·Wb (eqs. 27-28) and the overall gain.

    The sections are normalised to unit gain in their pass band:

    * ``s² / D1``                            high-pass of Wa, corner f1;
    * ``ω2² / D2``                           low-pass of Wa, corner f2;
    * ``ω4² (1 + s/ω3) / D4``                transition of Wb;
    * ``(ω6/ω5)² (s² + ω5/Q3 s + ω5²) / D6`` step of Wb, unit DC gain;

    with ``Dk = s² + (ωk/Q) s + ωk²``.  Their product times ``K`` is exactly
    eq. (28) times eq. (27), since ``K ω4² ω6² / (ω3 ω5²) = 2π K f4² f6² / (f3 f5²)``.
    """
    w1, w2, w3, w4, w5, w6 = (2.0 * np.pi * f for f in (c.f1, c.f2, c.f3, c.f4, c.f5, c.f6))
    r = (w6 / w5) ** 2
    sections = (
        _Section(w1, c.Q1, 1.0, 0.0, 0.0),
        _Section(w2, c.Q1, 0.0, 0.0, w2**2),
        _Section(w4, c.Q2, 0.0, w4**2 / w3, w4**2),
        _Section(w6, c.Q4, r, r * w5 / c.Q3, r * w5**2),
    )
    return sections, c.K


def _sperling_sections() -> tuple[tuple[_Section | _Section1, ...], float]:
    """B_z as ``g · a/(s + a) · s (s + z) / (s² + (ω/Q) s + ω²)``.

    With ``p = s/2π`` the numerator is ``(0.25/(2π)²) s (s + z)``,
    ``z = 2π √1.911 / 0.25``, and the denominator
    ``(0.0368/(2π)³) (s + a)(s² + (ω/Q) s + ω²)``, its roots found from the
    cubic; hence ``g = 0.588 · 0.25 · 2π / (0.0368 a)``.
    """
    d0, d1, d2, d3 = sperling.SPERLING_DEN
    roots = 2.0 * np.pi * np.roots([d3, d2, d1, d0])
    real = roots[np.argmin(np.abs(roots.imag))].real
    pair = roots[np.argmax(roots.imag)]
    a, w = -real, abs(pair)
    Q = w / (-2.0 * pair.real)
    z = 2.0 * np.pi * sperling.SPERLING_NUM[1] / sperling.SPERLING_NUM[2]
    gain = sperling.SPERLING_GAIN * sperling.SPERLING_NUM[2] * 2.0 * np.pi / (d3 * a)
    return (_Section1(a, 0.0, a), _Section(w, Q, 1.0, z, 0.0)), gain


@lru_cache(maxsize=8)
def _sections(standard: str) -> tuple[tuple[_Section | _Section1, ...], float]:
    if standard == "sperling":
        return _sperling_sections()
    return _wab_sections(_CONSTANTS[standard])


def _readonly(*arrays: np.ndarray) -> tuple[np.ndarray, ...]:
    for a in arrays:
        a.setflags(write=False)
    return arrays


def wab_response(s, standard: str = "en12299") -> np.ndarray:
    """The weighting W(s) (Wa·Wb of eqs. 27-28 by default) at complex frequencies s.

    Parameters
    ----------
    s : array_like of complex
        Laplace variable, rad/s (``s = j ω`` on the imaginary axis).
    standard : {"en12299", "iso2631-4", "iso2631-1", "sperling"}
        The weighting; see the module docstring (``"iso2631"`` is an alias
        of ``"iso2631-4"``).

    Returns
    -------
    ndarray of complex
        ``W(s)``, same shape as `s`, evaluated section by section.
    """
    sections, gain = _sections(check_standard(standard))
    s = np.asarray(s, dtype=complex)
    out = np.full(s.shape, gain, dtype=complex)
    for sec in sections:
        if isinstance(sec, _Section1):
            out *= (sec.b1 * s + sec.b0) / (s + sec.a)
        else:
            out *= (sec.b2 * s**2 + sec.b1 * s + sec.b0) / (s**2 + (sec.w / sec.Q) * s + sec.w**2)
    return out


def _iso_form_magnitude(c: _Constants, f: np.ndarray) -> np.ndarray:
    """``|Hh Hl Ht Hs|``, the factors of ISO 2631-1 Annex A in p = j 2π f.

    ``Hh = 1/(1 + ω1/(Q1 p) + (ω1/p)²)``, ``Hl = 1/(1 + p/(Q1 ω2) + (p/ω2)²)``,
    ``Ht = (1 + p/ω3)/(1 + p/(Q ω4) + (p/ω4)²)``,
    ``Hs = K (1 + p/(Q ω5) + (p/ω5)²)/(1 + p/(Q ω6) + (p/ω6)²)`` with the
    gain of eq. (27), ``Hs(0) = K``.
    """
    p = 2j * np.pi * f
    w1, w2, w3, w4, w5, w6 = (2.0 * np.pi * x for x in (c.f1, c.f2, c.f3, c.f4, c.f5, c.f6))
    with np.errstate(divide="ignore", invalid="ignore"):
        hh = 1.0 / (1.0 + w1 / (c.Q1 * p) + (w1 / p) ** 2)
    hh = np.where(f == 0.0, 0.0, hh)
    hl = 1.0 / (1.0 + p / (c.Q1 * w2) + (p / w2) ** 2)
    ht = (1.0 + p / w3) / (1.0 + p / (c.Q2 * w4) + (p / w4) ** 2)
    hs = c.K * (1.0 + p / (c.Q3 * w5) + (p / w5) ** 2) / (1.0 + p / (c.Q4 * w6) + (p / w6) ** 2)
    return np.abs(hh * hl * ht * hs)


def wab_magnitude(f_hz, standard: str = "en12299") -> np.ndarray:
    """Magnitude ``|W(j 2π f)|`` of a weighting, in the standard's own closed form.

    Not computed from the sections of :func:`wab_response`: the Wa·Wb-type
    weightings multiply the four factors of ISO 2631-1 Annex A (eqs. 27-28),
    each in ``p = j 2π f`` normalised to unit gain at ``p = 0`` or ``∞``;
    Sperling's B_z is its formula in f (see the module docstring).

    Parameters
    ----------
    f_hz : array_like of float
        Frequency, Hz, >= 0.
    standard : {"en12299", "iso2631-4", "iso2631-1", "sperling"}
        The weighting; see the module docstring.

    Returns
    -------
    ndarray of float
        The weighting factor (``|H_ab|`` of eq. 29 for EN 12299), same shape
        as `f_hz`.
    """
    standard = check_standard(standard)
    f_hz = np.asarray(f_hz, dtype=float)
    if standard == "sperling":
        return sperling.magnitude(f_hz)
    return _iso_form_magnitude(_CONSTANTS[standard], f_hz)


def _quadratic_roots(a1: float, a0: float) -> list[complex]:
    """Roots of ``s² + a1 s + a0``."""
    d = np.sqrt(complex(a1**2 / 4.0 - a0))
    return [-a1 / 2.0 + d, -a1 / 2.0 - d]


@lru_cache(maxsize=8)
def _poles_residues(standard: str) -> tuple[np.ndarray, np.ndarray]:
    sections, lead = _sections(standard)
    poles, zeros = [], []
    for sec in sections:
        if isinstance(sec, _Section1):
            poles.append(complex(-sec.a))
            b2, b1, b0 = 0.0, sec.b1, sec.b0
        else:
            poles += _quadratic_roots(sec.w / sec.Q, sec.w**2)
            b2, b1, b0 = sec.b2, sec.b1, sec.b0
        if b2 != 0.0:
            lead *= b2
            zeros += _quadratic_roots(b1 / b2, b0 / b2)
        elif b1 != 0.0:
            lead *= b1
            zeros.append(-b0 / b1)
        else:
            lead *= b0
    p = np.array(poles, dtype=complex)
    z = np.array(zeros, dtype=complex)
    r = np.array([lead * np.prod(pm - z) / np.prod(pm - np.delete(p, m)) for m, pm in enumerate(p)])
    return _readonly(p, r)


def wab_poles_residues(standard: str = "en12299") -> tuple[np.ndarray, np.ndarray]:
    """Poles and residues of a strictly proper weighting (Wa·Wb of eqs. 27-28 by default).

    ``W(s) = sum_i r_i / (s - p_i)`` over its simple poles (8 for the
    Wa·Wb-type weightings, 3 for Sperling's B_z).  Each residue is computed
    from the factors,
    ``r_m = k · prod_j (p_m - z_j) / prod_{i != m} (p_m - p_i)``,
    with the zeros ``z_j`` and the leading gain ``k`` of the factored form.

    Parameters
    ----------
    standard : {"en12299", "iso2631-4", "iso2631-1", "sperling"}
        The weighting; see the module docstring.

    Returns
    -------
    poles, residues : ndarray of complex, shape (n,)
        Read-only arrays; complex poles come in conjugate pairs.
    """
    return _poles_residues(check_standard(standard))


def _section_abcd(sec: _Section | _Section1) -> tuple[np.ndarray, ...]:
    """Scaled realization of one section.

    Second order: states ``x1' = ω x2``, ``x2' = -ω x1 - (ω/Q) x2 + ω u``, so
    that ``x1 = ω² u / D`` and ``x2 = ω s u / D``; the output
    ``y = b2 u + (b0 - b2 ω²)/ω² x1 + (b1 - b2 ω/Q)/ω x2`` gives the section.
    First order: ``x' = -a x + a u`` and ``y = b1 u + (b0 - b1 a)/a x``.
    """
    if isinstance(sec, _Section1):
        a = sec.a
        return (
            np.array([[-a]]),
            np.array([[a]]),
            np.array([[(sec.b0 - sec.b1 * a) / a]]),
            np.array([[sec.b1]]),
        )
    w, Q = sec.w, sec.Q
    A = np.array([[0.0, w], [-w, -w / Q]])
    B = np.array([[0.0], [w]])
    C = np.array([[(sec.b0 - sec.b2 * w**2) / w**2, (sec.b1 - sec.b2 * w / Q) / w]])
    D = np.array([[sec.b2]])
    return A, B, C, D


@lru_cache(maxsize=8)
def _abcd(standard: str) -> tuple[np.ndarray, ...]:
    sections, gain = _sections(standard)
    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = np.array([[gain]])
    for sec in sections:
        # series connection: u -> (A, B, C, D) -> (A2, B2, C2, D2) -> y
        A2, B2, C2, D2 = _section_abcd(sec)
        n, n2 = A.shape[0], A2.shape[0]
        A = np.block([[A, np.zeros((n, n2))], [B2 @ C, A2]])
        B = np.vstack([B, B2 @ D])
        C = np.hstack([D2 @ C, C2])
        D = D2 @ D
    return _readonly(A, B, C, D)


def wab_abcd(standard: str = "en12299") -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """State-space realization (A, B, C, D) of a weighting (Wa·Wb of eqs. 27-28 by default).

    A series cascade of the weighting's sections (for Wa·Wb: Wa high-pass,
    Wa low-pass, Wb transition, Wb step; for B_z: a first-order low-pass and
    a second-order section), each with states scaled by its natural
    frequency; the gain is applied at the input.

    Parameters
    ----------
    standard : {"en12299", "iso2631-4", "iso2631-1", "sperling"}
        The weighting; see the module docstring.

    Returns
    -------
    A : ndarray, shape (n, n)
        n = 8 for the Wa·Wb-type weightings, 3 for Sperling's B_z.
    B : ndarray, shape (n, 1)
    C : ndarray, shape (1, n)
    D : ndarray, shape (1, 1)
        Read-only arrays; ``D = 0`` since every weighting is strictly proper.
    """
    return _abcd(check_standard(standard))


def wab_system(
    standard: str = "en12299", *, input: str = "a", output: str = "a_w"
) -> ct.StateSpace:
    """A weighting (Wa·Wb of eqs. 27-28 by default) as a named python-control system.

    Parameters
    ----------
    standard : {"en12299", "iso2631-4", "iso2631-1", "sperling"}
        The weighting; see the module docstring.
    input, output : str
        Signal names of the unweighted and the weighted acceleration.

    Returns
    -------
    control.StateSpace
        Built from :func:`wab_abcd`, states named ``wab[0]``, ``wab[1]``, ...
    """
    import control as ct

    A, B, C, D = wab_abcd(standard)
    return ct.ss(
        A.copy(), B.copy(), C.copy(), D.copy(),
        inputs=[input], outputs=[output], states=[f"wab[{i}]" for i in range(A.shape[0])],
    )  # fmt: skip
