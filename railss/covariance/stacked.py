"""Covariances of many new vehicles at once: stacked preparation and residue tables.

A sweep that changes a suspension parameter, a mass or EI in every case has a
new vehicle per case, and preparing it (its eigenproblem, its residues and
the tables of :func:`railss.covariance.batched.covariance_batch`) costs more than its
covariance at a speed.  :func:`stack_prepare` prepares a list of vehicles of
one model together: per geometry (:func:`railss.model.assembly.geometry_key`) the
matrices are one product of the unit matrices, the eigenproblems (split into
the ± systems where that is exact, :mod:`railss.model.poles`), the weighted residues
(:func:`railss.covariance.spectral.weighted_residues`) and the tables
(:func:`railss.covariance.batched.stack_tables`) are stacked numpy operations, the same
arithmetic as the one-vehicle path.  :func:`stack_covariances` then gives Σ
for rows (vehicle, speed) by the batched residue form.

Vehicles the stacked route does not take (not asymptotically stable,
overflowing, ill-conditioned eigenvectors, a pole near a weighting pole, a
structure of real and complex poles unlike the others') and speeds whose
shaping poles meet a pole are left to the one-vehicle path
(:func:`railss.covariance.spectral.spectral_model`, :func:`railss.covariance.batched.covariances`),
which also reports their errors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.assembly import geometry_key, geometry_units, suspension_values
from ..model.eom import model_bending
from ..model.poles import stack_poles
from ..standards.weighting import wab_poles_residues
from ..track.excitation import axle_offsets, shaping_factor
from ..vehicle.params import Vehicle
from .batched import covariance_rows
from .spectral import _GAP, weighted_residues
from .tables import _BatchTables, stack_tables, take_rows

__all__ = [
    "CASE_SECONDS",
    "PREP_SECONDS",
    "VehicleStack",
    "case_cost",
    "fill_stacked",
    "stack_covariances",
    "stack_prepare",
]


@dataclass(frozen=True, eq=False)
class VehicleStack:
    """The speed-independent tables of many vehicles of one model and weighting.

    Parameters
    ----------
    model, standard : str
        Carbody model and weighting.
    group, row : ndarray of int, shape (n_vehicles,)
        Group and row of each vehicle in the tables; group -1 where the
        stacked route does not take the vehicle.
    poles : tuple of ndarray, complex, shape (n_rows, n)
        Poles of the weighted responses per group (for the shaping-pole gap).
    tables : tuple of NamedTuple
        Per group (one per structure of real and complex poles), the fields
        of :func:`railss.covariance.batched.batch_tables` (``near`` aside), each with a
        leading axis of the rows.
    """

    model: str
    standard: str
    group: np.ndarray
    row: np.ndarray
    poles: tuple
    tables: tuple


def stack_prepare(vehicles: list[Vehicle], model: str, standard: str = "en12299") -> VehicleStack:
    """Prepare many vehicles of one model together (see the module docstring).

    Parameters
    ----------
    vehicles : list of Vehicle
        Any geometries; one carbody description (as a sweep's vehicles share).
    model : {'flexible', 'rigid'}
    standard : str
        Weighting variant.

    Returns
    -------
    VehicleStack
        For each vehicle its row in the tables, or -1 for the one-vehicle
        path; the rows equal, to rounding, the tables that
        :func:`railss.covariance.spectral.spectral_model` prepares for each vehicle alone.
    """
    nv = len(vehicles)
    nb = model_bending(model, vehicles[0]) if nv else 0
    pw = wab_poles_residues(standard)[0]
    groups: dict[tuple, list[int]] = {}
    for i, v in enumerate(vehicles):
        groups.setdefault(geometry_key(v, nb), []).append(i)
    found = []  # (vehicle indices, weighted poles, residues, M, offsets)
    for members in groups.values():
        group = [vehicles[i] for i in members]
        k, c, m = suspension_values(group, nb)
        with np.errstate(all="ignore"):
            try:
                sp = stack_poles(geometry_units(group[0], nb), k, c, m)
            except (np.linalg.LinAlgError, ValueError):
                continue  # the one-vehicle path finds which and why
            lam = sp.lam
            gap = np.abs(lam[:, :, None] - pw) / np.abs(lam)[:, :, None]
            good = (
                np.all(np.isfinite(lam), axis=1)
                & np.all(np.isfinite(sp.rho), axis=(1, 2, 3))
                & np.all(lam.real < -1e-12 * np.abs(lam), axis=1)  # spectral.check_stable
                & (sp.condition < 1e8)
                & (gap.min(axis=(1, 2), initial=np.inf) > _GAP)
            )
        take = np.flatnonzero(good)
        if not len(take):
            continue
        poles, rG, M_GG = weighted_residues(sp.lam[take], sp.rho[take], sp.D0[take], standard)
        offsets = np.array([axle_offsets(group[i]) for i in take.tolist()])
        found.append((np.asarray(members)[take], poles, rG, M_GG, offsets))
    group, row = np.full(nv, -1), np.full(nv, -1)
    if not found:
        return VehicleStack(model, standard, group, row, (), ())
    index = np.concatenate([f[0] for f in found])
    poles, rG, M_GG, offsets = (np.concatenate([f[j] for f in found]) for j in range(1, 5))
    # the tables keep one pole of a complex pair: a group per count of Im p >= 0
    nh = np.count_nonzero(poles.imag >= 0, axis=1)
    all_poles, all_tables = [], []
    for g, count in enumerate(np.unique(nh).tolist()):
        same = np.flatnonzero(nh == count)
        group[index[same]], row[index[same]] = g, np.arange(len(same))
        kt, T = stack_tables(poles[same], rG[same], M_GG[same], offsets[same])
        all_tables.append(_BatchTables(kt, T, None))
        all_poles.append(poles[same])
    return VehicleStack(model, standard, group, row, tuple(all_poles), tuple(all_tables))


def stack_covariances(
    stack: VehicleStack, vehicle: np.ndarray, V: np.ndarray, track
) -> tuple[np.ndarray, np.ndarray]:
    """Σ of the weighted carbody-coordinate accelerations for rows (vehicle, speed).

    Parameters
    ----------
    stack : VehicleStack
    vehicle : ndarray of int, shape (m,)
        Index of each row's vehicle in the list given to :func:`stack_prepare`.
    V : ndarray, shape (m,)
        Speed of each row, m/s.
    track : float, str or TrackSpectrum
        One track for every row (:func:`railss.track.excitation.shaping_factor`).

    Returns
    -------
    sigma : ndarray, shape (m, nc, nc)
        Σ of the rows done (undefined elsewhere).
    done : ndarray of bool, shape (m,)
        Rows the stacked route took: the others (their vehicle outside the
        stack, or a shaping pole within the relative gap 1e-3 of a pole, the
        test of :func:`railss.covariance.batched.fallback_speeds`) are left to the
        one-vehicle path.
    """
    V = np.asarray(V, dtype=float)
    vehicle = np.asarray(vehicle, dtype=int)
    groups, rows = stack.group[vehicle], stack.row[vehicle]
    done = groups >= 0
    _, Oc, Or = shaping_factor(track)
    if abs(Oc - Or) < _GAP * max(Oc, Or):
        done[:] = False
    nc = stack.tables[0].kernel.R.shape[-1] // 4 if stack.tables else 0
    sigma = np.empty((len(V), nc, nc))
    for g, (poles, tb) in enumerate(zip(stack.poles, stack.tables, strict=True)):
        idx = np.flatnonzero(done & (groups == g))
        r = rows[idx]
        near = np.zeros(len(idx), dtype=bool)
        for Om in (Oc, Or):
            u = V[idx] * Om  # the shaping pole -u
            near |= np.any(np.abs(u[:, None] + poles[r]) < _GAP * u[:, None], axis=1)
        done[idx[near]] = False
        idx, r = idx[~near], r[~near]
        if len(idx):
            picked = _BatchTables(take_rows(tb.kernel, r), tb.T[r], None)
            sigma[idx] = covariance_rows(picked, V[idx], track)
    return sigma, done


def fill_stacked(spec, vehicles: list, runs: list, A: list, V: np.ndarray, sigma: dict) -> dict:
    """Σ of a sweep batch's runs by the stacked route, where it applies.

    Parameters
    ----------
    spec : railss.studies.sweep.Study
        What the cases evaluate: the stacked route takes the covariance
        method (its models, weighting and other indices' weightings).
    vehicles : list of Vehicle or Exception
        The vehicle of each run (an exception: skipped).
    runs : list of (lo, hi)
        Rows of each run (consecutive cases with one vehicle and one track).
    A : list of float
        The track constant of each run, unless ``spec.track`` gives the track.
    V : ndarray, shape (n,)
        Speed of each row, m/s.
    sigma : dict
        ``sigma[w][m]``, shape (n, nc, nc), per weighting and model: filled
        where done.

    Returns
    -------
    dict
        ``done[w][m]``, shape (n,): the rows filled.
    """
    models, weightings = spec.models, (spec.standard, *spec.weightings)
    tracks = A if spec.track is None else [spec.track] * len(runs)
    if spec.method != "covariance":
        vehicles = []
    n = len(V)
    vehicle = np.full(n, -1)
    keep = [i for i, v in enumerate(vehicles) if isinstance(v, Vehicle)]
    for j, i in enumerate(keep):
        vehicle[runs[i][0] : runs[i][1]] = j
    by_track: dict = {}
    for i in keep:
        by_track.setdefault(_track_key(tracks[i]), (tracks[i], []))[1].append(i)
    done = {w: [np.zeros(n, dtype=bool) for _ in models] for w in weightings}
    if not keep:
        return done
    listed = [vehicles[i] for i in keep]
    for w in weightings:
        for m, model in enumerate(models):
            stack = stack_prepare(listed, model, w)
            for track, members in by_track.values():
                rows = np.concatenate([np.arange(*runs[i]) for i in members])
                S, ok = stack_covariances(stack, vehicle[rows], V[rows], track)
                sigma[w][m][rows[ok]] = S[ok]
                done[w][m][rows[ok]] = True
    return done


def _track_key(track):
    return ("A", float(track)) if isinstance(track, int | float) else ("spectrum", id(track))


PREP_SECONDS = 1.5e-4
"""Estimated CPU time to prepare a new vehicle for one model and weighting, stacked, s."""

CASE_SECONDS = 1.5e-5
"""Estimated CPU time of a case besides its vehicle's preparation (Σ, points, profile), s."""


def case_cost(axes, spec) -> float:
    """Estimated seconds of work per case of a sweep, for the size of its parallel tasks.

    Parameters
    ----------
    axes : sequence of (name, values)
        Every axis of the grid (:func:`railss.studies.cases.grid_axes`).
    spec : railss.studies.sweep.Study
        What each case evaluates.

    Returns
    -------
    float
        ``PREP_SECONDS`` per new vehicle (a vehicle is new where an axis
        other than the speed and the track changes), model and weighting,
        shared among the cases of a vehicle, plus ``CASE_SECONDS``; three
        times that for the Lyapunov and integral methods and the closed loop.
    """
    sizes = {name: len(values) for name, values in axes}
    shared = sizes.get("speed_kmh", 1) * sizes.get("track_A", 1)
    per_vehicle = PREP_SECONDS * len(spec.models) * (1 + len(spec.weightings))
    slow = spec.method != "covariance" or "skyhook" in sizes
    return (3.0 if slow else 1.0) * (per_vehicle / shared + CASE_SECONDS * len(spec.models))
