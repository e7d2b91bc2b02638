"""
A million-case study on a Dask cluster
======================================

A design study of a million cases on a Dask cluster, written in parts as it runs.

The grid is EI x k_zc x speed: vehicles of every bending stiffness and
secondary stiffness, each at 25 speeds from 40 to 360 km/h on the poor track.
A case is one vehicle at one speed: N_MV (eq. 29) at the three reference
points for the flexible and the rigid carbody, the critical point, and the
maximum of N_MV(x) along the whole carbody.

How it runs:

* the client ships each task the grid's axes and a range of case indices (a few
  kilobytes, whatever the number of cases); the worker builds its cases
  (:meth:`railss.studies.cases.CaseTable.from_axes`), evaluates them
  (:meth:`railss.studies.sweep.Study.run`) and writes its part, one row per case,
  ``part-000012.csv`` (or ``.parquet`` when pyarrow is installed), atomically;
* a part's name is its chunk index: when a worker dies, Dask runs its task
  again elsewhere and the part is written whole, once (a re-run replaces it);
* the client only counts the cases of the parts done, for the progress bar.

With ``--scheduler`` the workers must see OUTPUT_DIR (a shared file system)
and have railss installed.

Usage::

    python examples/million_cases.py OUTPUT_DIR                  # 2000 cases, seconds
    python examples/million_cases.py OUTPUT_DIR --cases 1000000  # the full study
    python examples/million_cases.py OUTPUT_DIR --cases 1000000 --scheduler tcp://host:8786
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from concurrent.futures import as_completed
from pathlib import Path

import numpy as np

from railss.engine import dask_executor
from railss.io.output import atomic_path
from railss.studies.cases import CaseTable, grid_axes
from railss.studies.chunks import BATCH, Study

N_SPEEDS = 25
MAX_CHUNK = 40 * BATCH  # 10 240 cases: a few seconds of work per task
PART_GLOB = "part-*"
TEMP_GLOB = ".part-*.tmp"  # left by a worker killed while writing (see railss.io.output)


def study_axes(n_cases: int) -> tuple:
    """Axes EI x k_zc x speed with at least ``n_cases`` cases (the first are run)."""
    n_vehicles = math.ceil(n_cases / N_SPEEDS)
    n_ei = math.ceil(math.sqrt(n_vehicles))
    n_kzc = math.ceil(n_vehicles / n_ei)
    axes = {
        "EI": np.linspace(1.5e9, 9.5e9, n_ei),
        "k_zc": np.linspace(0.3e6, 1.2e6, n_kzc),
    }
    return grid_axes(axes, speeds_kmh=np.linspace(40.0, 360.0, N_SPEEDS), track="poor")


def part_columns(study: Study, names: tuple[str, ...]) -> list[str]:
    cols = ["case", *names, "speed_kmh", "track_A"]
    for model in study.models:
        cols += [f"N_MV_{model}_{p}" for p in study.labels]
        cols += [f"critical_{model}", f"x_max_{model}", f"N_max_{model}"]
    return [*cols, "error"]


def run_part(study: Study, axes: tuple, index: int, start: int, stop: int, out_dir: str) -> int:
    """Evaluate cases ``start:stop`` and write them as part ``index``; the number of cases."""
    cases = CaseTable.from_axes(axes, start, stop)
    result = study.run(cases, axes)
    n, labels = len(cases), np.array(study.labels)
    columns = [cases.index, *cases.settings.T, cases.speed_kmh, cases.track_A]
    critical = result.critical_index
    for m in range(len(study.models)):
        columns += [*result.N_MV[:, m].T]
        columns += [np.where(critical[:, m] >= 0, labels[critical[:, m]], "")]
        columns += [result.x_max[:, m], result.N_max[:, m]]
    columns.append(np.array([result.errors.get(i, "") for i in cases.index.tolist()]))
    header = part_columns(study, cases.names)
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        pq = None
    if pq is not None:
        path = Path(out_dir) / f"part-{index:06d}.parquet"
        with atomic_path(path) as tmp:
            pq.write_table(pa.table(dict(zip(header, columns, strict=True))), tmp)
    else:
        path = Path(out_dir) / f"part-{index:06d}.csv"
        lists = [c.tolist() for c in columns]
        with atomic_path(path) as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(header)
            w.writerows(
                ["" if isinstance(v, float) and v != v else v for v in row]
                for row in zip(*lists, strict=True)
            )
    return n


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description="A design study of a million cases on a Dask cluster."
    )
    parser.add_argument("out_dir", nargs="?", default="railss-output", type=Path)
    parser.add_argument("--cases", type=int, default=2000, help="cases to run (default 2000)")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler")
    parser.add_argument("--workers", type=int, default=2, help="local cluster size (default 2)")
    parser.add_argument("--chunk", type=int, help="cases per task (default: ~5 s of work)")
    parser.add_argument("--model", choices=("both", "flexible", "rigid"), default="both")
    args = parser.parse_args(argv)
    out = args.out_dir.absolute()
    out.mkdir(parents=True, exist_ok=True)
    for stale in [*out.glob(PART_GLOB), *out.glob(TEMP_GLOB)]:  # of an earlier run
        stale.unlink()

    study = Study(models=args.model)
    axes = study_axes(args.cases)
    n = args.cases
    chunk = args.chunk or min(MAX_CHUNK, max(BATCH, math.ceil(n / (4 * args.workers))))
    ranges = [(k, lo, min(lo + chunk, n)) for k, lo in enumerate(range(0, n, chunk))]

    from tqdm import tqdm

    t0 = time.perf_counter()
    workers = None if args.scheduler else args.workers
    with dask_executor(workers, args.scheduler) as ex:
        t_up = time.perf_counter()
        futures = [ex.submit(run_part, study, axes, k, lo, hi, str(out)) for k, lo, hi in ranges]
        with tqdm(total=n, unit="case", file=sys.stderr, desc="study", mininterval=1) as bar:
            for f in as_completed(futures):
                bar.update(f.result())
    t_end = time.perf_counter()
    for temp in out.glob(TEMP_GLOB):
        temp.unlink(missing_ok=True)
    parts = sorted(out.glob(PART_GLOB))
    print(
        f"{n} cases in {len(parts)} parts -> {out}\n"
        f"{t_end - t_up:.1f} s on the cluster: {n / (t_end - t_up):.0f} cases/s "
        f"({t_end - t0:.1f} s, {n / (t_end - t0):.0f} cases/s with start-up)"
    )
    return 0


if __name__ == "__main__":
    status = main()
    if status:  # (the gallery runs the script in its own process: no exit on success)
        sys.exit(status)
