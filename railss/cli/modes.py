"""``railss modes``: natural frequencies, damping ratios and labels."""

from __future__ import annotations

import argparse

from ..model.modal import modal_analysis
from .common import add_model_option, add_vehicle_options, vehicle_from
from .provenance import provenance

HELP = "natural frequencies, damping ratios and mode labels"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_model_option(parser, both=False)
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument(
        "--plot", metavar="FILE", help="also save the mode-shape figure (.png, .pdf, .svg)"
    )
    add_vehicle_options(parser)


def run(args: argparse.Namespace) -> int:
    if args.plot is not None:  # an empty path is an error, not "no plot"
        from ..io.figure import check_figure_path

        check_figure_path(args.plot, "--plot")
    vehicle = vehicle_from(args)
    result = modal_analysis(vehicle, args.model)
    prov = provenance(args, vehicle, "modes", models=args.model, method="eigenvalues", track=False)
    if args.plot is not None:
        _save_plot(result, args.plot)
    if args.json:
        prov.emit_json(result.to_dict())
    else:
        prov.print(result.table())
    return 0


def _save_plot(result, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from ..io.figure import save_figure

    fig = np.atleast_1d(result.plot())[0].figure
    try:
        save_figure(fig, path, option="--plot", dpi=110)
    finally:
        plt.close(fig)
