"""``railss figures``: the paper's Figures 2-6 written to a directory."""

from __future__ import annotations

import argparse

from ..errors import InputError
from ..studies.figures import FIGURES, FORMATS, write_figures
from .common import add_vehicle_options, vehicle_from
from .provenance import provenance

MAX_DPI = 600
"""Largest ``--dpi``: the widest figure (13.2 x 4.2 in) is then 20 Mpixel, an 80 MB buffer."""

HELP = "write the paper's Figures 2-6 (N_MV, model error, EI, zeta_c, zeta_b)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--out",
        metavar="DIR",
        required=True,
        help="output directory: new, empty, or earlier figures (written whole or not at all)",
    )
    parser.add_argument("--format", choices=FORMATS, default="png", help="file format (png)")
    parser.add_argument(
        "--only",
        metavar="N",
        action="append",
        help="figure number 2-6 (comma-separated or repeatable; default all)",
    )
    parser.add_argument(
        "--dpi", type=int, default=110, help=f"resolution of PNG files, 10-{MAX_DPI} (110)"
    )
    parser.add_argument("--json", action="store_true", help="list the files written as JSON")
    add_vehicle_options(parser)


def run(args: argparse.Namespace) -> int:
    which = None
    if args.only:
        which = [p.strip() for item in args.only for p in item.split(",") if p.strip()]
        for name in which:
            if f"fig{name}" not in FIGURES and name not in FIGURES:
                raise InputError("--only", name, "must be a figure number 2-6")
    if not 10 <= args.dpi <= MAX_DPI:
        raise InputError("--dpi", args.dpi, f"must satisfy 10 <= dpi <= {MAX_DPI}")
    vehicle = vehicle_from(args)
    paths = write_figures(
        args.out, fmt=args.format, vehicle=vehicle, which=which, dpi=args.dpi, option="--out"
    )
    prov = provenance(args, vehicle, "figures", models="both", method="covariance", track=False)
    if args.json:
        prov.emit_json({"files": [str(p) for p in paths]})
    else:
        prov.print("\n".join(str(p) for p in paths))
    return 0
