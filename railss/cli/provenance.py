"""What produced an output: the header line of every text output and JSON's ``"inputs"``.

Every text output of a ``railss`` command starts with one line such as::

    # railss comfort: vehicle Table 1 with k_zc=2.4e+06; track poor; model flexible; ...

and every JSON output has a top-level ``"inputs"`` object: ``vehicle`` (the
parameters that differ from Table 1, name -> value), ``vehicle_file`` (the
``--params`` file or null), ``track``, ``models``, ``method``, ``controller``
(or null) and ``railss_version``.

The vehicle notes of :func:`vehicle_notes` go to stderr: a ``--set`` value
equal to a Table 1 *total* for its element count (``k_zc = 2.4e6`` is Table
1's ``4k_zc``; the symbol is per spring element), and a mass changed without
its pitch inertia (``--scale-inertia`` keeps the radius of gyration).  They are
held (:func:`hold_notes`) until the command ends and printed only when it
succeeds (:func:`release_notes`): a command refused with status 2 prints its
one error line alone.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from dataclasses import dataclass

from .. import __version__
from ..vehicle.modaldata import BeamCarbody
from ..vehicle.params import PARAMETER_NAMES, Vehicle

__all__ = [
    "ELEMENT_COUNTS",
    "INERTIA_OF",
    "Provenance",
    "hold_notes",
    "provenance",
    "release_notes",
    "scale_inertia",
    "vehicle_changes",
    "vehicle_notes",
]

ELEMENT_COUNTS = {
    "k_zc": 4, "c_zc": 4, "k_xc": 2, "c_xc": 2, "k_thc": 2, "c_thc": 2,
    "k_zb": 4, "c_zb": 4, "a_c": 2, "a_b": 2,
}  # fmt: skip
"""How many elements Table 1's printed total counts (``4k_zc = 2.4 MN/m``, ``2a_c = 19 m``)."""

INERTIA_OF = {"m_c": "J_c", "m_b": "J_b"}
"""Each body's mass and the pitch inertia that goes with it."""

_TABLE1 = Vehicle()


def _defaults() -> dict[str, float]:
    return {f.name: f.default for f in dataclasses.fields(Vehicle) if f.name in PARAMETER_NAMES}


_HELD: list[str] = []  # notes of the running command, printed when it has succeeded


def hold_notes(lines: list[str]) -> None:
    """Keep stderr notes until the command ends (:func:`release_notes`).

    Parameters
    ----------
    lines : list of str
        Whole lines, each starting ``railss: note:``.

    Returns
    -------
    None
    """
    _HELD.extend(lines)


def release_notes(succeeded: bool) -> None:
    """Print the held notes on stderr if the command succeeded, and forget them.

    Parameters
    ----------
    succeeded : bool
        False for a command that ends with an error (its one line is all stderr says).

    Returns
    -------
    None
    """
    lines = _HELD[:]
    _HELD.clear()
    if succeeded:
        for line in lines:
            print(line, file=sys.stderr)


def vehicle_notes(values: dict[str, float], *, scaled: bool = False) -> list[str]:
    """The stderr notes on a vehicle's given values (the file's and ``--set``'s, merged).

    Parameters
    ----------
    values : dict of str to float
        The values given, by name.
    scaled : bool
        Whether ``--scale-inertia`` was given (no note on an unscaled inertia).

    Returns
    -------
    list of str
        One line per note, each starting ``railss: note:``.
    """
    table1 = _defaults()
    notes = []
    for name, count in ELEMENT_COUNTS.items():
        if name not in values:
            continue
        total = count * table1[name]
        if math.isclose(float(values[name]), total, rel_tol=1e-9):
            notes.append(
                f"railss: note: {name}={values[name]:g} equals Table 1's total {count}{name} "
                f"= {total:g}; {name} is per element (Table 1: {table1[name]:g}), "
                f"so this is {count}x Table 1"
            )
    for mass, inertia in INERTIA_OF.items():
        if mass in values and inertia not in values and not scaled:
            notes.append(
                f"railss: note: {mass} changed without {inertia}: {inertia} keeps Table 1's "
                f"{table1[inertia]:g} kg m^2 (--scale-inertia scales it with {mass})"
            )
    return notes


def scale_inertia(values: dict[str, float]) -> dict[str, float]:
    """``values`` with each pitch inertia scaled with its changed mass (same radius of gyration).

    An inertia given explicitly is kept.

    Parameters
    ----------
    values : dict of str to float

    Returns
    -------
    dict of str to float
        A new table: ``J = J_Table1 · m / m_Table1`` for each changed mass.
    """
    table1 = _defaults()
    out = dict(values)
    for mass, inertia in INERTIA_OF.items():
        if mass in out and inertia not in out:
            out[inertia] = table1[inertia] * float(out[mass]) / table1[mass]
    return out


def vehicle_changes(vehicle: Vehicle) -> dict[str, object]:
    """The parameters of ``vehicle`` that differ from Table 1, name -> value (SI).

    A carbody other than the paper's two-mode beam adds ``n_bending`` (a
    beam) or ``modes`` (the modal data's source).

    Parameters
    ----------
    vehicle : Vehicle

    Returns
    -------
    dict
    """
    out: dict[str, object] = {
        n: getattr(vehicle, n)
        for n in PARAMETER_NAMES
        if getattr(vehicle, n) != getattr(_TABLE1, n)
    }
    carbody = vehicle.carbody
    if isinstance(carbody, BeamCarbody):
        if carbody.n_bending != _TABLE1.carbody.n_bending:
            out["n_bending"] = carbody.n_bending
    else:
        out["modes"] = str(carbody.to_dict().get("source") or "modal data")
    return out


def _track(args: argparse.Namespace):
    """The track as given on the command line: a name, an A (float) or {"file": path}."""
    if getattr(args, "track_file", None) is not None:
        return {"file": args.track_file}
    if getattr(args, "track_A", None) is not None:
        return float(args.track_A)
    raw = getattr(args, "track", None)
    if raw is None:
        return "poor"
    try:
        return float(raw)
    except ValueError:
        return raw


def _controller(args: argparse.Namespace):
    if getattr(args, "skyhook", None) is not None:
        return {"skyhook": float(args.skyhook)}
    if getattr(args, "controller", None) is not None:
        return {"file": args.controller}
    return None


@dataclass(frozen=True)
class Provenance:
    """The inputs of one command's output; :meth:`header` and :meth:`inputs` show them.

    Parameters
    ----------
    command : str
        The command's name.
    vehicle : dict
        The parameters that differ from Table 1 (:func:`vehicle_changes`).
    vehicle_file : str or None
        The ``--params`` file.
    track : str, float, dict or None
        A track name, the A of eq. (23), ``{"file": path}``, or None when the
        output does not depend on a track.
    models : tuple of str or None
        The carbody model(s).
    method : str or None
        How the result was computed.
    controller : dict or None
        ``{"skyhook": C}``, ``{"file": path}`` or None.
    """

    command: str
    vehicle: dict
    vehicle_file: str | None
    track: object
    models: tuple[str, ...] | None
    method: str | None
    controller: object

    def inputs(self) -> dict[str, object]:
        """The JSON ``"inputs"`` object.

        Returns
        -------
        dict
            ``vehicle``, ``vehicle_file``, ``track``, ``models``, ``method``,
            ``controller`` and ``railss_version``.
        """
        return {
            "vehicle": dict(self.vehicle),
            "vehicle_file": self.vehicle_file,
            "track": self.track,
            "models": None if self.models is None else list(self.models),
            "method": self.method,
            "controller": self.controller,
            "railss_version": __version__,
        }

    def header(self) -> str:
        """The one header line of a text output.

        Returns
        -------
        str
            ``# railss COMMAND: vehicle ...; track ...; model ...; method ...``
            (and ``; controller ...`` with one), without a newline.
        """
        changes = ", ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                            for k, v in self.vehicle.items())  # fmt: skip
        if self.vehicle_file is not None:
            vehicle = f"vehicle {self.vehicle_file}" + (f" ({changes})" if changes else "")
        else:
            vehicle = "vehicle Table 1" + (f" with {changes}" if changes else "")
        parts = [vehicle]
        if self.track is not None:
            track = self.track
            if isinstance(track, dict):
                track = f"file {track['file']}"
            elif isinstance(track, float):
                track = f"A={track:g} rad m"
            parts.append(f"track {track}")
        if self.models:
            label = "models" if len(self.models) > 1 else "model"
            parts.append(f"{label} {'+'.join(self.models)}")
        if self.method is not None:
            parts.append(f"method {self.method}")
        if self.controller is not None:
            c = self.controller
            parts.append(
                f"controller skyhook C={c['skyhook']:g} N s/m" if "skyhook" in c
                else f"controller {c['file']}"
            )  # fmt: skip
        return f"# railss {self.command}: " + "; ".join(parts)

    def print(self, text: str) -> None:
        """Print the header line, then ``text``, on stdout.

        Parameters
        ----------
        text : str
            The command's text output.
        """
        sys.stdout.write(self.header() + "\n" + text.rstrip("\n") + "\n")

    def emit_json(self, payload: dict) -> None:
        """Print ``payload`` as indented JSON with ``"inputs"`` first.

        Parameters
        ----------
        payload : dict
            The command's JSON document.
        """
        json.dump({"inputs": self.inputs(), **payload}, sys.stdout, indent=2)
        sys.stdout.write("\n")


def provenance(
    args: argparse.Namespace,
    vehicle: Vehicle,
    command: str,
    *,
    models=None,
    method: str | None = None,
    track: bool = True,
) -> Provenance:
    """The :class:`Provenance` of one command's output.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options (``--params``, the track and controller options).
    vehicle : Vehicle
        The vehicle used.
    command : str
        The command's name.
    models : str or sequence of str, optional
        The carbody model(s) used (``both`` is the flexible and the rigid).
    method : str, optional
        How the result was computed (``covariance``, ``integral``, ``time domain``, ...).
    track : bool
        Whether the output depends on a track.

    Returns
    -------
    Provenance
    """
    if isinstance(models, str):
        models = ("flexible", "rigid") if models == "both" else (models,)
    return Provenance(
        command=command,
        vehicle=vehicle_changes(vehicle),
        vehicle_file=getattr(args, "params", None),
        track=_track(args) if track else None,
        models=None if models is None else tuple(models),
        method=method,
        controller=_controller(args),
    )
