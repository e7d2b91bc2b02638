"""``railss matrices``: the model's matrices for MATLAB, NumPy or JSON.

The file holds the state space ``A, B, C, D`` (MATLAB: ``ss(A, B, C, D)``) of
:func:`railss.model.statespace.vehicle_system` (with ``--actuators``, of
:func:`railss.active.plant.plant`: the secondary actuator forces as inputs),
the second-order matrices of eqs. (7)-(22) in physical coordinates,
``Mq q'' + Cq q' + Kq q = Rq eta + Pq eta'`` (+ ``Bfq u`` with the actuators),
and ``state_names``, ``input_names``, ``output_names`` and ``coordinates``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.output import atomic_path, check_output_file, output_errors
from .common import (
    POINT_OPTIONS,
    add_model_option,
    add_point_options,
    add_vehicle_options,
    option_names,
    point_arguments,
    vehicle_from,
)
from .provenance import provenance

HELP = "write the state space A, B, C, D and the matrices M, C, K, R, P of eqs. (7)-(22)"

FORMATS = ("mat", "npz", "json")
"""Suffixes of ``--out``: a MATLAB MAT-file, a NumPy archive or JSON."""

NAME_KEYS = ("state_names", "input_names", "output_names", "coordinates")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_model_option(parser, both=False)
    parser.add_argument(
        "--actuators",
        action="store_true",
        help="the plant with the secondary actuator forces F_sec1, F_sec2 as inputs "
        "(and the pivot velocities, strokes and bogie accelerations as outputs)",
    )
    add_point_options(parser)
    parser.add_argument(
        "--out", metavar="FILE", required=True, help="output file: .mat (MATLAB), .npz or .json"
    )
    add_vehicle_options(parser)


def system_matrices(vehicle, model: str, *, actuators: bool = False, at=None, x=None) -> dict:
    """The arrays ``railss matrices`` writes, by name.

    Parameters
    ----------
    vehicle : Vehicle
    model : {'flexible', 'rigid'}
    actuators : bool
        The plant of :func:`railss.active.plant.plant` (forces as inputs).
    at, x
        Carbody points of the outputs, as for :func:`railss.ride.comfort_index.comfort`.

    Returns
    -------
    dict
        ``A, B, C, D, Mq, Cq, Kq, Rq, Pq`` (and ``Bfq`` with the actuators)
        as arrays; the names of :data:`NAME_KEYS` as lists of str.
    """
    if actuators:
        from ..active.plant import actuated_model, plant

        sys = plant(vehicle, model, at=at, x=x)
        eom = actuated_model(vehicle, model)
    else:
        from ..model.eom import physical_model
        from ..model.statespace import vehicle_system

        sys = vehicle_system(vehicle, model, at=at, x=x)
        eom = physical_model(vehicle, model)
    out = {
        "A": np.asarray(sys.A), "B": np.asarray(sys.B),
        "C": np.asarray(sys.C), "D": np.asarray(sys.D),
        "Mq": eom.M, "Cq": eom.C, "Kq": eom.K, "Rq": eom.R, "Pq": eom.P,
    }  # fmt: skip
    if actuators:
        out["Bfq"] = eom.Bf
    out["state_names"] = list(sys.state_labels)
    out["input_names"] = list(sys.input_labels)
    out["output_names"] = list(sys.output_labels)
    out["coordinates"] = list(eom.coordinates)
    return out


def _format(path: str) -> str:
    check_output_file(path, "--out")
    fmt = Path(path).suffix[1:].lower()
    if fmt not in FORMATS:
        raise InputError("--out", path, "must end in .mat, .npz or .json")
    return fmt


def write_matrices(data: dict, path: str, inputs: dict) -> None:
    """Write :func:`system_matrices` to ``path`` whole or not at all (format from the suffix).

    Parameters
    ----------
    data : dict
        The arrays and names.
    path : str
        A ``.mat``, ``.npz`` or ``.json`` file.
    inputs : dict
        The provenance (:meth:`railss.cli.provenance.Provenance.inputs`), stored
        as ``inputs`` (JSON text in the MAT and NumPy files).
    """
    fmt = _format(path)
    with output_errors("--out", path), atomic_path(path) as tmp:
        if fmt == "json":
            doc = {"inputs": inputs}
            doc.update({k: v.tolist() if isinstance(v, np.ndarray) else v for k, v in data.items()})
            tmp.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
            return
        arrays = {k: np.array(v, dtype=object) if k in NAME_KEYS else v for k, v in data.items()}
        arrays["inputs"] = json.dumps(inputs)
        with open(tmp, "wb") as fh:
            if fmt == "mat":
                from scipy.io import savemat

                savemat(fh, arrays, do_compression=True)
            else:
                names = {k: np.array(v, dtype=str) for k, v in data.items() if k in NAME_KEYS}
                np.savez(fh, **{**arrays, **names, "inputs": np.array(arrays["inputs"])})


def run(args: argparse.Namespace) -> int:
    _format(args.out)  # before any work
    vehicle = vehicle_from(args)
    at, xs = point_arguments(args)
    with option_names(POINT_OPTIONS):
        data = system_matrices(vehicle, args.model, actuators=args.actuators, at=at, x=xs)
    method = "state space of eqs. (7)-(22)" + (", actuators" if args.actuators else "")
    prov = provenance(args, vehicle, "matrices", models=args.model, method=method, track=False)
    write_matrices(data, args.out, prov.inputs())
    shapes = ", ".join(
        f"{k} {v.shape[0]}x{v.shape[1]}" for k, v in data.items() if isinstance(v, np.ndarray)
    )
    prov.print(f"wrote {args.out}: {shapes}")
    return 0
