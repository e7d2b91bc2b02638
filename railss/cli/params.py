"""``railss params``: the full parameter set the model will use."""

from __future__ import annotations

import argparse

from ..vehicle.equipment import static_axle_loads
from ..vehicle.paramfile import write_vehicle
from ..vehicle.params import parameter_doc
from .common import add_vehicle_options, option_names, vehicle_from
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
    parser.add_argument(
        "--write",
        metavar="FILE",
        help="also write the parameters (and [[equipment]]) as a TOML file for --params",
    )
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
    equipment = [item.to_dict() for item in vehicle.equipment]
    if getattr(args, "write", None):
        with option_names({"path": "--write"}):
            write_vehicle(vehicle, args.write)
    loads = static_axle_loads(vehicle)
    if args.json:
        prov.emit_json(
            {
                "parameters": primary,
                "carbody": carbody,
                "equipment": equipment,
                "derived": derived,
                "static_axle_loads_N": list(loads),
            }
        )
        return 0
    lines = ["parameters (SI):"]
    lines += [f"  {k:<7} = {v:<14.8g} {parameter_doc(k)}" for k, v in primary.items()]
    if carbody["kind"] == "beam":
        lines.append(f"carbody: uniform beam, {carbody['n_bending']} bending modes (eqs. 2-5)")
    else:
        labels = ", ".join(f"{m['label']} {m['f_hz']:.4g} Hz" for m in carbody["modes"])
        lines.append(f"carbody: modal data from {carbody['source']}: {labels}")
    for i, item in enumerate(vehicle.equipment, start=1):
        lines.append(
            f"equipment {i}: {item.mass:g} kg at x = {item.x:g} m on {item.frequency_hz:g} Hz "
            f"mounts, zeta = {item.zeta:g} (k_e = {item.stiffness:.6g} N/m, "
            f"c_e = {item.damping:.6g} N s/m)"
        )
    lines.append("derived:")
    lines += [f"  {k:<7} = {v:.8g}" for k, v in derived.items()]
    lines.append("static axle loads [N]: " + ", ".join(f"{q:.6g}" for q in loads))
    prov.print("\n".join(lines))
    return 0
