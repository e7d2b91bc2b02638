"""Modal analysis: natural frequencies, damping ratios and labelled mode shapes.

The eigenvalues of the first-order system come in complex pairs
``λ = -ζ ω_n ± i ω_n sqrt(1 - ζ²)``; each pair is one mode with natural
frequency ``ω_n = |λ|`` and damping ratio ``ζ = -Re λ / |λ|``.  An overdamped
degree of freedom gives two real eigenvalues, which are paired into one mode
with ``ω_n = sqrt(λ₁ λ₂)`` and ``ζ = -(λ₁ + λ₂) / (2 ω_n) >= 1``.

Each mode is labelled by the motion that carries most of its kinetic energy
``M_ii |q_i|²``: carbody bounce, carbody pitch, first bending, second bending,
bogie bounce, bogie pitch or bogie longitudinal, or ``equipment <i>`` for the
mode of a suspended equipment item (:mod:`railss.vehicle.equipment`) on its
mounts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..vehicle.argument import as_vehicle
from ..vehicle.carbody import carbody_labels, carbody_symmetries
from ..vehicle.params import Vehicle
from .eom import physical_model
from .statespace import first_order

__all__ = ["LABELS", "ModalResult", "Mode", "modal_analysis"]

_GROUPS = {
    "z_c": "carbody bounce",
    "theta_c": "carbody pitch",
    "T_2": "first bending",
    "T_3": "second bending",
    "z_b1": "bogie bounce",
    "z_b2": "bogie bounce",
    "theta_b1": "bogie pitch",
    "theta_b2": "bogie pitch",
    "x_b1": "bogie longitudinal",
    "x_b2": "bogie longitudinal",
}
UNSYMMETRIC_SHARE = 0.5
"""Share of a vehicle mode's squared shape on asymmetric carbody modes that makes it unsymmetric."""

LABELS = tuple(dict.fromkeys(_GROUPS.values()))
"""The mode labels, in the order of the coordinates."""


def _group(coordinate: str) -> str:
    if coordinate in _GROUPS:
        return _GROUPS[coordinate]
    if coordinate.startswith("z_e"):  # z_e2 -> equipment 2
        return f"equipment {coordinate[3:]}"
    return f"bending {int(coordinate.split('_')[1]) - 1}"  # T_4 -> bending 3, ...


@dataclass(frozen=True)
class Mode:
    """One vibration mode of the equations of motion (eqs. 17-22).

    Parameters
    ----------
    frequency_hz : float
        Undamped natural frequency ω_n / 2π, Hz, with ``ω_n = |λ|`` for a
        complex pair of eigenvalues λ of the first-order system,
        ``sqrt(λ₁ λ₂)`` for two real ones.
    damping_ratio : float
        ``ζ = -Re λ / |λ|`` (>= 1 for an overdamped degree of freedom, where it
        is ``-(λ₁ + λ₂) / (2 ω_n)``).  Eq. (32)'s ζ_c and ζ_b are one-mass
        estimates; the modes' own ratios differ (at Table 1 the carbody
        bounce has ζ = 0.091 against ζ_c = 0.121).
    label : str
        Dominant motion, one of :data:`LABELS` (or ``bending N`` for N > 2,
        the label of a mode of modal data, or ``equipment N`` for the item N
        on its mounts):
        the group of coordinates holding most of the modal kinetic energy
        ``M_ii |q_i|²``.
    symmetry : str
        ``symmetric`` or ``antisymmetric`` about the carbody centre, the two
        uncoupled subsystems of eqs. (15)-(16) (the half holding more of the
        shape; an equipment item's own motion counts in neither), or
        ``unsymmetric`` when at least :data:`UNSYMMETRIC_SHARE` of the shape
        lies on asymmetric modes of modal data.
    shape : ndarray
        Mode shape in physical coordinates, real, largest component +1.
    energy_share : dict of str to float
        Share of the modal kinetic energy per label; the shares add up to 1.
    """

    frequency_hz: float
    damping_ratio: float
    label: str
    symmetry: str
    shape: np.ndarray
    energy_share: dict[str, float]

    def to_dict(self) -> dict[str, object]:
        """Frequency, damping ratio, label and symmetry (for JSON).

        Returns
        -------
        dict
            ``{"frequency_hz", "damping_ratio", "label", "symmetry"}``; the
            shape and the energy shares are left out.
        """
        return {
            "frequency_hz": self.frequency_hz,
            "damping_ratio": self.damping_ratio,
            "label": self.label,
            "symmetry": self.symmetry,
        }


@dataclass(frozen=True)
class ModalResult:
    """The modes of one vehicle model, sorted by natural frequency.

    Returned by :func:`modal_analysis`.  Indexing and ``len`` go over the
    modes.

    Parameters
    ----------
    model : str
        ``"flexible"`` (eqs. 1-22 with the bending modes of eq. 2) or
        ``"rigid"`` (no bending modes).
    coordinates : tuple of str
        Physical coordinates the mode shapes refer to (``z_c``, ``theta_c``,
        ``T_2``, ..., ``x_b2``).
    modes : tuple of Mode
        One mode per degree of freedom, by increasing frequency.
    vehicle : Vehicle
        The vehicle analysed.
    """

    model: str
    coordinates: tuple[str, ...]
    modes: tuple[Mode, ...]
    vehicle: Vehicle

    def __len__(self) -> int:
        return len(self.modes)

    def __getitem__(self, i: int) -> Mode:
        return self.modes[i]

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Natural frequencies, Hz."""
        return np.array([m.frequency_hz for m in self.modes])

    @property
    def damping_ratios(self) -> np.ndarray:
        """Damping ratios."""
        return np.array([m.damping_ratio for m in self.modes])

    def find(self, label: str) -> list[Mode]:
        """The modes with a given label.

        Parameters
        ----------
        label : str
            One of :data:`LABELS` (or ``bending N``).

        Returns
        -------
        list of Mode
            In order of frequency; empty when no mode has the label.
        """
        return [m for m in self.modes if m.label == label]

    def to_dict(self) -> dict[str, list[dict[str, object]]]:
        """The modes as plain data (the ``railss modes --json`` document).

        Returns
        -------
        dict
            ``{"modes": [{"frequency_hz", "damping_ratio", "label", "symmetry"},
            ...]}``, one entry per mode (see :meth:`Mode.to_dict`).
        """
        return {"modes": [m.to_dict() for m in self.modes]}

    def to_pandas(self):
        """The modes as a table with one row per mode (needs pandas).

        Returns
        -------
        pandas.DataFrame
            Columns ``frequency_hz``, ``damping_ratio``, ``label`` and
            ``symmetry`` (as in :meth:`to_dict`), then one ``share_<label>``
            column per label present, the mode's share of kinetic energy
            (0 where a mode has none); indexed by mode number from 1.
        """
        import pandas as pd

        labels = list(dict.fromkeys(k for m in self.modes for k in m.energy_share))
        rows = [
            {**m.to_dict(), **{f"share_{k}": m.energy_share.get(k, 0.0) for k in labels}}
            for m in self.modes
        ]
        columns = ["frequency_hz", "damping_ratio", "label", "symmetry"]
        columns += [f"share_{k}" for k in labels]
        index = pd.RangeIndex(1, len(rows) + 1, name="mode")
        return pd.DataFrame(rows, columns=columns, index=index)

    def table(self) -> str:
        """A readable table of the modes (the ``railss modes`` output).

        Returns
        -------
        str
            A title line, a header, then one line per mode: number, frequency
            (Hz), damping ratio, label and symmetry.
        """
        w = max([20, *(len(m.label) + 1 for m in self.modes)])  # modal data bring their labels
        lines = [
            f"{self.model} carbody: {len(self.modes)} modes",
            f"{'#':>3}  {'f [Hz]':>9}  {'zeta':>7}  {'label':<{w}} symmetry",
        ]
        for i, m in enumerate(self.modes, 1):
            f, z = m.frequency_hz, m.damping_ratio
            lines.append(f"{i:>3}  {f:9.3f}  {z:7.4f}  {m.label:<{w}} {m.symmetry}")
        return "\n".join(lines)

    __str__ = table

    def plot(self, ax=None, **kwargs):
        """Mode-shape plot (carbody line and bogies); see :mod:`railss.plots.modes`.

        Parameters
        ----------
        ax : matplotlib Axes or array of Axes, optional
            Where to draw; new axes when omitted.
        **kwargs
            Passed to :func:`railss.plots.modes.plot_mode_shapes`.

        Returns
        -------
        matplotlib Axes or array of Axes
            The axes drawn on.
        """
        from ..plots.modes import plot_mode_shapes

        return plot_mode_shapes(self, ax=ax, **kwargs)


def _symmetry(shape: np.ndarray, coordinates: tuple[str, ...], carbody: dict[str, str]) -> str:
    """``symmetric``, ``antisymmetric`` or ``unsymmetric``: the part of the shape that dominates.

    ``carbody`` gives each flexible coordinate's symmetry.  The squares of the
    shape's entries fall into the symmetric half of eqs. (15)-(16), the
    antisymmetric half, or the carbody's ``asymmetric`` modes (modal data).
    A mode with at least :data:`UNSYMMETRIC_SHARE` of the squares on the
    asymmetric modes is ``unsymmetric``; otherwise the larger half names it.
    """
    idx = {c: i for i, c in enumerate(coordinates)}
    sym = [idx["z_c"], *(idx[c] for c, s in carbody.items() if s == "symmetric")]
    anti = [idx["theta_c"], *(idx[c] for c, s in carbody.items() if s == "antisymmetric")]
    odd = [idx[c] for c, s in carbody.items() if s == "asymmetric"]
    plus = shape[sym] @ shape[sym]
    minus = shape[anti] @ shape[anti]
    rest = shape[odd] @ shape[odd]
    for a, b, s in (("z_b1", "z_b2", 1), ("theta_b1", "theta_b2", -1), ("x_b1", "x_b2", -1)):
        plus += (shape[idx[a]] + s * shape[idx[b]]) ** 2
        minus += (shape[idx[a]] - s * shape[idx[b]]) ** 2
    if rest >= UNSYMMETRIC_SHARE * (plus + minus + rest):
        return "unsymmetric"
    return "symmetric" if plus >= minus else "antisymmetric"


def _check_resolved(lam: np.ndarray) -> float:
    """Refuse eigenvalues that double precision cannot tell from zero or from unstable.

    ``eig`` is backward stable: each computed λ is exact for a matrix within
    about ``n ε ‖A‖`` of A, and ``‖A‖ >= |λ|_max``, so no eigenvalue is known
    better than ``tol = n ε |λ|_max`` in absolute terms.  A physical vehicle
    (masses > 0, stiffness positive definite, damping >= 0) has every λ in the
    closed left half-plane and none at zero; an eigenvalue within ``tol`` of
    zero, or more than ``tol`` to its right, is rounding: the vehicle's
    slowest and fastest motions are too far apart to be resolved together,
    and no frequency or damping ratio computed from it would mean anything.

    Returns ``tol``, below which a real part is indistinguishable from 0.
    """
    if not np.all(np.isfinite(lam)):
        raise InputError("vehicle", "parameters", "give eigenvalues that are not finite")
    tol = lam.size * np.finfo(float).eps * np.abs(lam).max()
    if np.abs(lam).min() <= tol or lam.real.max() > tol:
        raise InputError(
            "vehicle",
            "parameters",
            f"give modes too far apart to resolve in double precision (|λ| from "
            f"{np.abs(lam).min():.3g} to {np.abs(lam).max():.3g} 1/s)",
        )
    return float(tol)


def modal_analysis(
    vehicle: Vehicle | None = None, model: str = "flexible", *, n_bending: int | None = None
) -> ModalResult:
    """Natural frequencies, damping ratios and mode shapes of the vehicle.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    model : {'flexible', 'rigid'}
    n_bending : int, optional
        Flexible carbody modes (:func:`railss.model.eom.model_bending`); all of
        the vehicle's carbody by default.

    Returns
    -------
    ModalResult
        One mode per degree of freedom, sorted by frequency.

    Raises
    ------
    InputError
        ``vehicle`` is not a :class:`~railss.vehicle.params.Vehicle`, or its
        eigenvalues cannot be resolved in double precision (named
        ``vehicle``).
    """
    vehicle = as_vehicle(vehicle)
    eom = physical_model(vehicle, model, n_bending=n_bending)
    A, _ = first_order(eom)
    if not np.all(np.isfinite(A)):
        raise InputError("vehicle", "parameters", "give a state matrix that is not finite")
    lam, vec = np.linalg.eig(A)
    tol = _check_resolved(lam)
    n = eom.n_dof
    mass = np.diag(eom.M)
    flexible = [c for c in eom.coordinates if c.startswith("T_")]
    names = dict(zip(flexible, carbody_labels(vehicle, len(flexible)), strict=True))
    sym = dict(zip(flexible, carbody_symmetries(vehicle, len(flexible)), strict=True))

    def group(c: str) -> str:
        return names.get(c) or _group(c)

    def describe(q: np.ndarray) -> tuple[str, dict[str, float], np.ndarray]:
        energy = mass * np.abs(q) ** 2
        share: dict[str, float] = {}
        for c, e in zip(eom.coordinates, energy / energy.sum(), strict=True):
            share[group(c)] = share.get(group(c), 0.0) + float(e)
        k = int(np.argmax(np.abs(q)))
        real = np.real(q * np.exp(-1j * np.angle(q[k])))
        return max(share, key=share.get), share, real / real[k]

    modes = []
    complex_ = np.flatnonzero(lam.imag > 0)
    for i in complex_:
        wn = abs(lam[i])
        label, share, shape = describe(vec[:n, i])
        # an undamped mode's Re λ is rounding: report ζ = 0, not ±1e-16
        decay = -lam[i].real if abs(lam[i].real) > tol else 0.0
        modes.append((wn, decay / wn, label, shape, share))
    # real roots of overdamped degrees of freedom: pair the two roots of the same
    # motion (dominant label and symmetry), then whatever is left, by size
    real = np.flatnonzero(lam.imag == 0)
    real = real[np.argsort(lam[real].real)]
    groups: dict[tuple[str, str], list[int]] = {}
    for i in real:
        label, _, shape = describe(vec[:n, i])
        groups.setdefault((label, _symmetry(shape, eom.coordinates, sym)), []).append(int(i))
    pairs, rest = [], []
    for members in groups.values():
        pairs += list(zip(members[::2], members[1::2], strict=False))
        if len(members) % 2:
            rest.append(members[-1])
    rest.sort(key=lambda i: lam[i].real)
    pairs += list(zip(rest[::2], rest[1::2], strict=True))
    for i, j in pairs:
        wn = np.sqrt(lam[i].real * lam[j].real)
        label, share, shape = describe(vec[:n, i] + vec[:n, j])
        modes.append((wn, -(lam[i].real + lam[j].real) / (2 * wn), label, shape, share))
    modes.sort(key=lambda m: m[0])
    return ModalResult(
        model,
        eom.coordinates,
        tuple(
            Mode(
                float(wn / (2 * np.pi)),
                float(z) + 0.0,  # no -0.0 for an undamped mode
                label,
                _symmetry(shape, eom.coordinates, sym),
                shape,
                share,
            )
            for wn, z, label, shape, share in modes
        ),
        vehicle,
    )
