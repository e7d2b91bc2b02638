r"""The closed loop as channels with tangents: vehicle parameters and the controller's own.

:func:`railss.active.closedloop.closed_loop` closes ``u = L (S C_k x_k + S D_k y)``
with ``L = (I − S D_k D_F)⁻¹``.  Every closed-loop matrix is a product of the
plant's, the controller's and ``L``; their tangents follow by the product
rule with ``dL = L (S dD_k D_F + S D_k dD_F) L``:

* a vehicle parameter moves the plant (``dA_p``, ``dB_p`` of the first-order
  form, :func:`railss.model.tangents.parameter_tangents`; the sensor rows
  ``C = [S_q, S_v] + S_a A[n:]`` move with the acceleration rows);
* a controller parameter θ moves ``(A_k, B_k, C_k, D_k)``: the caller gives
  ``(dA_k/dθ, dB_k/dθ, dC_k/dθ, dD_k/dθ)`` of the realization the loop
  uses (:func:`railss.active.closedloop.controller_matrices`), which is how a
  parametrised family of controllers is tuned.

The actuator forces are a channel too: ``u = U_x x + U_k x_k + U_e e`` with
``U_x = L S D_k C_m``, ``U_k = L S C_k``, ``U_e = L S D_k D_e`` (the rows of the
actuators the controller drives), whose tangents are the ``dU`` of the loop.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..covariance.gradient import Channel
from ..covariance.suspension import _force_tangents, suspension_rows
from ..errors import InputError
from ..model.assembly import geometry_units
from ..model.tangents import parameter_tangents
from ..vehicle.carbody import carbody_points
from .closedloop import ClosedLoop
from .plant import actuated_model, plant_matrices, sensor_rows

__all__ = ["check_controller_tangents", "loop_channels"]


def check_controller_tangents(cl: ClosedLoop, tangents: Mapping) -> dict[str, tuple]:
    """The controller tangents ``{name: (dA_k, dB_k, dC_k, dD_k)}``, shapes checked.

    Parameters
    ----------
    cl : ClosedLoop
        Whose controller realization the tangents must match.
    tangents : mapping
        ``{name: (dA_k, dB_k, dC_k, dD_k)}``.

    Returns
    -------
    dict of str to tuple of ndarray

    Raises
    ------
    InputError
        Named ``controller gradient``, for a tangent of the wrong shapes or not finite.
    """
    if not isinstance(tangents, Mapping):
        rule = "must be a mapping of names to four arrays (dA_k, dB_k, dC_k, dD_k)"
        raise InputError("controller_gradient", tangents, rule)
    Ak, Bk, Ck, Dk = cl.wiring[5]
    out = {}
    for name, parts in tangents.items():
        try:
            arrs = tuple(np.asarray(p, dtype=float) for p in parts)
        except (TypeError, ValueError):
            arrs = ()
        if len(arrs) != 4 or any(
            a.shape != b.shape or not np.isfinite(a).all()
            for a, b in zip(arrs, (Ak, Bk, Ck, Dk), strict=False)
        ):
            rule = (
                f"must be four finite arrays (dA_k, dB_k, dC_k, dD_k) of the shapes "
                f"{Ak.shape}, {Bk.shape}, {Ck.shape}, {Dk.shape}"
            )
            raise InputError("controller gradient", name, rule)
        out[str(name)] = arrs
    return out


def loop_channels(
    cl: ClosedLoop,
    names: Sequence[str],
    controller_tangents: Mapping | None = None,
    *,
    forces: bool = False,
) -> tuple[Channel, ...]:
    """Closed-loop carbody accelerations and suspension outputs (and forces), with tangents.

    Parameters
    ----------
    cl : ClosedLoop
    names : sequence of str
        Vehicle parameters (:data:`railss.model.sensitivity.PARAMETERS`).
    controller_tangents : mapping, optional
        ``{name: (dA_k, dB_k, dC_k, dD_k)}``, the derivatives of the
        controller's realization with respect to its own parameters.
    forces : bool
        Also the actuator forces, in the controller's output order
        (``cl.actuators``), N.

    Returns
    -------
    acc, susp : Channel
        Tangents of ``names`` first, then of the controller's parameters.
    force : Channel
        Only for ``forces=True``: the actuator forces.
    """
    vehicle, model = cl.vehicle, cl.model
    nb, act_x, at, xs, k_in, (Ak, Bk, Ck, Dk), S = cl.wiring
    ktan = check_controller_tangents(cl, controller_tangents or {})
    eom = actuated_model(vehicle, model, n_bending=nb, actuators_x=act_x)
    points = carbody_points(vehicle, at or None, [*xs, *act_x] or None)
    pm = plant_matrices(
        vehicle, model, at=at or None, x=[*xs, *act_x] or None, actuators_x=act_x, n_bending=nb
    )
    sel = [pm.outputs.index(name) for name in k_in]
    _, _, _, Sa = sensor_rows(vehicle, eom, points)
    Sa = Sa[sel]
    n, nc, nk = eom.n_dof, 2 + nb, Ak.shape[0]
    q = len(names) + len(ktan)
    dpA, dpB = np.zeros((q, *pm.A.shape)), np.zeros((q, *pm.B.shape))
    if names:
        units = geometry_units(vehicle, nb)
        dpA[: len(names)], dpB[: len(names)] = parameter_tangents(
            vehicle, nb, eom, units, names, forces=True
        )
    dK = [np.zeros((q, *a.shape)) for a in (Ak, Bk, Ck, Dk)]
    for i, parts in enumerate(ktan.values()):
        for d, p in zip(dK, parts, strict=True):
            d[len(names) + i] = p
    dAk, dBk, dCk, dDk = dK
    C_all, D_all = pm.C[sel], pm.D[sel]
    Cm, Dme, DmF = C_all, D_all[:, :8], D_all[:, 8:]
    dCm = Sa @ dpA[:, n:]
    dDm = Sa @ dpB[:, n:]
    dDme, dDmF = dDm[..., :8], dDm[..., 8:]
    Dt = S @ Dk
    Lg = np.linalg.inv(np.eye(len(S)) - Dt @ DmF)
    dDt = S @ dDk
    dLg = Lg @ (dDt @ DmF + Dt @ dDmF) @ Lg
    Ux, Uk, Ue = Lg @ Dt @ Cm, Lg @ S @ Ck, Lg @ Dt @ Dme
    dUx = dLg @ Dt @ Cm + Lg @ dDt @ Cm + Lg @ Dt @ dCm
    dUk = dLg @ S @ Ck + Lg @ S @ dCk
    dUe = dLg @ Dt @ Dme + Lg @ dDt @ Dme + Lg @ Dt @ dDme
    _Be, Bu = pm.B[:, :8], pm.B[:, 8:]
    dBe, dBu = dpB[..., :8], dpB[..., 8:]
    dA = np.concatenate(
        [
            np.concatenate([dpA + dBu @ Ux + Bu @ dUx, dBu @ Uk + Bu @ dUk], axis=2),
            np.concatenate(
                [
                    dBk @ (Cm + DmF @ Ux) + Bk @ (dCm + dDmF @ Ux + DmF @ dUx),
                    dAk + dBk @ DmF @ Uk + Bk @ (dDmF @ Uk + DmF @ dUk),
                ],
                axis=2,
            ),
        ],
        axis=1,
    )
    dB = np.concatenate(
        [dBe + dBu @ Ue + Bu @ dUe, dBk @ (Dme + DmF @ Ue) + Bk @ (dDme + dDmF @ Ue + DmF @ dUe)],
        axis=1,
    )
    _Cz, DzF = pm.A[n : n + nc], pm.B[n : n + nc, 8:]
    dCz, dDze, dDzF = dpA[:, n : n + nc], dpB[:, n : n + nc, :8], dpB[:, n : n + nc, 8:]
    dC_acc = np.concatenate([dCz + dDzF @ Ux + DzF @ dUx, dDzF @ Uk + DzF @ dUk], axis=2)
    dD_acc = dDze + dDzF @ Ue + DzF @ dUe
    acc = Channel(cl.A, cl.B, cl.C_acc, cl.D_acc, dA, dB, dC_acc, dD_acc)
    Cs, Ds = suspension_rows(vehicle, nb, 2 * n + nk)
    dCs, dDs = _force_tangents(Cs, Ds, vehicle, [*names, *ktan], n)
    susp = Channel(cl.A, cl.B, Cs, Ds, dA, dB, dCs, dDs)
    if not forces:
        return acc, susp
    used = [int(np.flatnonzero(S[:, i])[0]) for i in range(S.shape[1])]  # K's outputs
    Cf = np.concatenate([Ux, Uk], axis=1)[used]
    dCf = np.concatenate([dUx, dUk], axis=2)[:, used]
    force = Channel(cl.A, cl.B, Cf, Ue[used], dA, dB, dCf, dUe[:, used])
    return acc, susp, force
