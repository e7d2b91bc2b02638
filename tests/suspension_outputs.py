"""The suspension outputs written from their definitions, for the tests' independent routes.

Shared by ``test_gradient.py`` (the direct frequency integral) and
``test_suspension_time.py`` (the simulated run); it uses no code of
:mod:`railss.covariance.suspension`, only the physical assembly's coordinates and the
carbody shapes.
"""

from __future__ import annotations

import numpy as np

from railss.vehicle.carbody import carbody_shape


def suspension_rows(v, eom):
    """Rows of d_sec1-2, d_prim1-4 and Q_dyn1-4 (bogie 1 leads) on q, q', η and η'.

    A deflection is the upper body minus the lower one: the carbody at the pivot minus
    the bogie, the bogie at the axle minus the track under it; Q_dyn is the primary
    spring plus damper force of both sides of the axle, 2 k_zb d_prim + 2 c_zb d_prim'.

    Returns
    -------
    Cq, Cv : ndarray, shape (10, n)
        On the displacements q and the velocities q' of ``eom.coordinates``.
    De, Dd : ndarray, shape (10, 4)
        On the track irregularities η and their rates η' under the four axles.
    """
    n, pos = eom.n_dof, {c: i for i, c in enumerate(eom.coordinates)}
    pivots = np.array([v.L / 2 - v.a_c, v.L / 2 + v.a_c])
    w = carbody_shape(v, pivots, 2)
    Cq, Cv, De, Dd = np.zeros((10, n)), np.zeros((10, n)), np.zeros((10, 4)), np.zeros((10, 4))
    for i in (0, 1):
        Cq[i, :4] = w[i]
        Cq[i, pos[f"z_b{i + 1}"]] -= 1.0
        for j, side in ((2 * i, 1.0), (2 * i + 1, -1.0)):
            Cq[2 + j, pos[f"z_b{i + 1}"]], Cq[2 + j, pos[f"theta_b{i + 1}"]] = 1.0, side * v.a_b
            De[2 + j, j] = -1.0
            Cq[6 + j], Cv[6 + j] = 2 * v.k_zb * Cq[2 + j], 2 * v.c_zb * Cq[2 + j]
            De[6 + j, j], Dd[6 + j, j] = -2 * v.k_zb, -2 * v.c_zb
    return Cq, Cv, De, Dd
