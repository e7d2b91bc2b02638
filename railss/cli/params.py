"""``railss params``: the full parameter set the model will use."""

from __future__ import annotations

import argparse

from ..vehicle.params import parameter_doc
from .common import add_vehicle_options, vehicle_from
from .provenance import provenance

HELP = "print the vehicle parameters and the derived quantities"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register ``--json`` and the vehicle options (``--params``, ``--set``, ``--modes``, ...).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The ``params`` sub-command's parser.
    """
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    add_vehicle_options(parser)


def run(args: argparse.Namespace) -> int:
    """Print the primary parameters, the carbody and the derived quantities (eqs. 5 and 32).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        0; a bad vehicle raises :class:`~railss.errors.InputError` instead.
    """
    vehicle = vehicle_from(args)
    primary, derived = vehicle.to_dict(), vehicle.derived()
    carbody = vehicle.carbody.to_dict()
    prov = provenance(args, vehicle, "params", track=False)
    if args.json:
        prov.emit_json({"parameters": primary, "carbody": carbody, "derived": derived})
        return 0
    lines = ["parameters (SI):"]
    lines += [f"  {k:<7} = {v:<14.8g} {parameter_doc(k)}" for k, v in primary.items()]
    if carbody["kind"] == "beam":
        lines.append(f"carbody: uniform beam, {carbody['n_bending']} bending modes (eqs. 2-5)")
    else:
        labels = ", ".join(f"{m['label']} {m['f_hz']:.4g} Hz" for m in carbody["modes"])
        lines.append(f"carbody: modal data from {carbody['source']}: {labels}")
    lines.append("derived:")
    lines += [f"  {k:<7} = {v:.8g}" for k, v in derived.items()]
    prov.print("\n".join(lines))
    return 0
