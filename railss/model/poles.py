r"""Poles and residues of the carbody accelerations, for a stack of vehicles of one geometry.

For each vehicle the carbody-coordinate accelerations per unit displacement
under axle j are ``H_j(s) = Σ_v rho[j, v] / (s - p_v) + D0[j]`` with the
poles ``p_v`` of the first-order form (:mod:`railss.model.statespace`) and the
residues ``rho[j, v, c] = (V⁻¹ B_eff)[v, j] (C V)[c, v]``.

With equal bogies and a carbody whose flexible modes are each symmetric or
antisymmetric about its centre at the pivots (the beam's T_2, T_4, ... and
T_3, T_5, ...), the change of coordinates of eqs. (15)-(16) splits the model
exactly into the symmetric and antisymmetric systems of eqs. (21)-(22): two
eigenproblems of half the size (two 10×10 for the paper's flexible model,
two 8×8 for the rigid one) in place of one.  The split is decided per
geometry on the unit matrices of :mod:`railss.model.assembly` (every one must be
block diagonal to rounding); a carbody that couples the two systems (modal
data of an unsymmetric carbody) takes the full eigenproblem.  An equipment
item's coordinate joins the symmetric system: an item at the centre
(``x = L/2``) couples only to bounce and the symmetric modes, and the split
holds; an item anywhere else couples the two, and the geometry takes the full
eigenproblem, as unsymmetric modal data do.  Both routes give the same poles
and residues, in their own order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .assembly import Units
from .memo import Derived

__all__ = ["Block", "StackPoles", "split_blocks", "stack_poles"]

_SPLIT_TOL = 1e-13  # off-block part of a unit matrix, relative to its largest entry


@dataclass(frozen=True, eq=False)
class Block(Derived):
    """One decoupled system of a geometry: its unit matrices in its own coordinates.

    Parameters
    ----------
    U : ndarray, shape (4 + nb, d, d)
        The unit matrices (:class:`railss.model.assembly.Units`) of the block's
        combined equations and coordinates.
    U_R : ndarray, shape (d, 4)
        Its unit input matrix (per axle).
    mass : ndarray of int, shape (d,)
        Which physical degree of freedom's mass each coordinate carries.
    carbody : ndarray of int, shape (nc_b,)
        The carbody coordinates (z_c, theta_c, T_n) of its first ``nc_b``
        coordinates.
    """

    U: np.ndarray
    U_R: np.ndarray
    mass: np.ndarray
    carbody: np.ndarray


@dataclass(frozen=True, eq=False)
class StackPoles:
    """Poles and residues of a stack of vehicles (leading axis: the vehicle).

    Parameters
    ----------
    lam : ndarray, complex, shape (nv, ns)
        Poles.
    rho : ndarray, complex, shape (nv, 4, ns, nc)
        Residues ``rho[j, v, c]`` of ``H_j``.
    D0 : ndarray, shape (nv, 4, nc)
        Feedthrough ``D0[j, c]``.
    condition : ndarray, shape (nv,)
        ``‖V‖_F ‖V⁻¹‖_F`` of the eigenvectors (an upper bound of their
        2-norm condition number), for
        :attr:`railss.covariance.spectral.SpectralModel.residue_form_ok`.
    """

    lam: np.ndarray
    rho: np.ndarray
    D0: np.ndarray
    condition: np.ndarray


def split_blocks(units: Units, split: bool = True) -> tuple[Block, ...]:
    """The decoupled systems of a geometry: the ± split if exact, else the whole model.

    Parameters
    ----------
    units : Units
        The geometry's unit matrices (:func:`railss.model.assembly.geometry_units`).
    split : bool
        Try the split of eqs. (15)-(16); False gives the whole model as one
        block (the reference route).

    Returns
    -------
    tuple of Block
        Two blocks (symmetric, antisymmetric) or one.
    """
    return units.derived(("poles.blocks", split), lambda: _blocks(units, split))


def _blocks(units: Units, split: bool) -> tuple[Block, ...]:
    n, nc = units.n_dof, 2 + units.n_bending
    whole = (Block(units.U, units.U_R, np.arange(n), np.arange(nc)),)
    blocks = _split(units) if split else None
    return blocks or whole


def _split(units: Units) -> tuple[Block, ...] | None:
    n, nc, U = units.n_dof, 2 + units.n_bending, units.U
    # a mode is symmetric when its deflections at the two pivots agree (then its
    # slopes are opposite); the unit matrix of its modal stiffness is e_n e_nᵀ and
    # its pivot values sit in the secondary vertical unit U[0] (rows z_b1, z_b2)
    zb1, zb2 = nc, nc + 3
    w1, w2 = -U[0][:nc, zb1] / 2, -U[0][:nc, zb2] / 2  # 2 g g^T with g = w - e_zb
    sym = [0] + [i for i in range(2, nc) if abs(w1[i] - w2[i]) <= abs(w1[i] + w2[i])]
    anti = [i for i in range(1, nc) if i not in sym]
    equipment = list(range(nc + 6, n))  # z_e: symmetric unless the check below finds it not
    cols, mass, groups = [], [], []
    for group, signs, extra in ((sym, (1, -1, -1), equipment), (anti, (-1, 1, 1), [])):
        start = len(cols)
        for i in group:
            col = np.zeros(n)
            col[i] = 1.0
            cols.append(col)
            mass.append(i)
        for d, sign in enumerate(signs):  # (z_b, theta_b, x_b) of both bogies
            col = np.zeros(n)
            col[nc + d], col[nc + 3 + d] = 1.0, sign
            cols.append(col)
            mass.append(nc + d)
        for i in extra:
            col = np.zeros(n)
            col[i] = 1.0
            cols.append(col)
            mass.append(i)
        groups.append((np.arange(start, len(cols)), np.array(group)))
    S = np.column_stack(cols)
    W = np.linalg.inv(S)  # the combined equations: bogie rows average the two bogies'
    Up = W @ U @ S
    U_Rp = W @ units.U_R
    (a, _), (b, _) = groups
    for u in Up:
        if np.abs(u[np.ix_(a, b)]).max(initial=0) > _SPLIT_TOL * np.abs(u).max(initial=0):
            return None
        if np.abs(u[np.ix_(b, a)]).max(initial=0) > _SPLIT_TOL * np.abs(u).max(initial=0):
            return None
    mass = np.array(mass)
    return tuple(
        Block(
            np.ascontiguousarray(Up[:, idx][:, :, idx]),
            np.ascontiguousarray(U_Rp[idx]),
            mass[idx],
            carbody,
        )
        for idx, carbody in groups
    )


def _eig(A: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and right eigenvectors of a stack of real matrices, complex (LAPACK dgeev)."""
    lam, V = np.linalg.eig(A)
    return lam.astype(complex, copy=False), V.astype(complex, copy=False)


def stack_poles(
    units: Units, k: np.ndarray, c: np.ndarray, m: np.ndarray, *, split: bool = True
) -> StackPoles:
    """Poles and residues of each vehicle of a stack, by the ± split where it is exact.

    Parameters
    ----------
    units : Units
        The geometry's unit matrices.
    k, c : ndarray, shape (nv, 4 + nb)
        Coefficients of the unit matrices (:func:`railss.model.assembly.suspension_values`).
    m : ndarray, shape (nv, 8 + nb)
        Diagonals of the mass matrices.
    split : bool
        Use the ± split when the geometry allows it (False: the full
        eigenproblem, the reference route).

    Returns
    -------
    StackPoles

    Raises
    ------
    numpy.linalg.LinAlgError
        When an eigenproblem does not converge or the eigenvectors are singular.
    """
    nc = 2 + units.n_bending
    blocks = split_blocks(units, split)
    sizes = {len(b.mass) for b in blocks}
    # blocks of one size are solved as one stack (block-major): one eig call for both
    groups = [blocks] if len(sizes) == 1 else [(b,) for b in blocks]
    kc = np.concatenate([k, c], axis=1)
    found = [_solve(_stacked_units(g, nc), kc, m, k[:, 3], c[:, 3]) for g in groups]
    if len(found) == 1:
        lam, rho, D0, norm_v, norm_vi = found[0]
    else:
        lam = np.concatenate([f[0] for f in found], axis=1)
        rho = np.concatenate([f[1] for f in found], axis=2)
        D0 = sum(f[2] for f in found)
        norm_v, norm_vi = sum(f[3] for f in found), sum(f[4] for f in found)
    return StackPoles(lam, rho, D0, np.sqrt(norm_v * norm_vi))


def _stacked_units(group: tuple[Block, ...], nc: int) -> tuple:
    """Per block of a group, stacked: the units of ``[K | C]``, the masses, the outputs.

    Kept on the group's first block (the blocks of a geometry are kept on its units).
    """
    return group[0].derived(("poles.group", len(group), nc), lambda: _group_units(group, nc))


def _group_units(group: tuple[Block, ...], nc: int) -> tuple:
    d, n_units = len(group[0].mass), len(group[0].U)
    KC = np.zeros((len(group), 2 * n_units, d, 2 * d))
    place = np.zeros((len(group), nc, len(group[0].carbody)))
    for i, b in enumerate(group):
        KC[i, :n_units, :, :d] = b.U  # [K | C] = [k | c] @ units
        KC[i, n_units:, :, d:] = b.U
        place[i, b.carbody, np.arange(len(b.carbody))] = 1.0
    top = np.concatenate([np.zeros((d, d)), np.eye(d)], axis=1)  # q' = q'
    out = (
        KC.reshape(len(group), 2 * n_units, -1),
        np.array([b.mass for b in group]),
        np.array([b.U_R for b in group])[:, None],
        place[:, None],
        top,
    )
    return out


def _solve(units: tuple, kc: np.ndarray, m: np.ndarray, k_zb: np.ndarray, c_zb: np.ndarray):
    """Poles, residues, feedthrough and eigenvector norms of a group of blocks."""
    KC, mass, U_R, place, top = units
    nb_, nv = len(KC), len(kc)
    d = top.shape[0]
    Minv = (1.0 / m[:, mass]).transpose(1, 0, 2)[..., None]  # (blocks, nv, d, 1)
    # one vector-matrix product per vehicle: its bits do not depend on the stack
    A = np.empty((nb_, nv, 2 * d, 2 * d))
    A[:, :, :d] = top  # q' = q'
    lower = A[:, :, d:]
    lower[...] = np.matmul(kc[:, None, :], KC[:, None]).reshape(nb_, nv, d, 2 * d)
    lower *= -Minv  # [-M⁻¹K | -M⁻¹C]
    MU = Minv * U_R  # M⁻¹ U_R: B_eta = k_zb MU, B_dot = c_zb MU
    B_dot = c_zb[:, None, None] * MU
    # B_eff = B + A B_dot = [B_dot; B_eta - M⁻¹C B_dot]; its carbody rows are D0
    B_eff = np.concatenate([B_dot, k_zb[:, None, None] * MU + lower[..., d:] @ B_dot], axis=2)
    C_acc = np.matmul(place, A[:, :, d : d + place.shape[-1]])  # (blocks, nv, nc, 2d)
    D0 = np.matmul(place, B_eff[:, :, d : d + place.shape[-1]]).sum(axis=0)  # (nv, nc, 4)
    lam, V = _eig(A.reshape(nb_ * nv, 2 * d, 2 * d))
    V_inv = np.linalg.inv(V)
    left = np.matmul(V_inv, B_eff.reshape(nb_ * nv, 2 * d, 4))  # (., 2d, 4)
    right = np.matmul(C_acc.reshape(nb_ * nv, -1, 2 * d), V)  # (., nc, 2d)
    rho = np.swapaxes(left, 1, 2)[:, :, :, None] * np.swapaxes(right, 1, 2)[:, None]
    rho = rho.reshape(nb_, nv, 4, 2 * d, -1).transpose(1, 2, 0, 3, 4).reshape(nv, 4, -1, len(D0[0]))
    lam = lam.reshape(nb_, nv, 2 * d).transpose(1, 0, 2).reshape(nv, -1)
    # squared Frobenius norms, summed over the blocks (those of the block-diagonal V)
    nv_ = np.square(V.view(float)).reshape(nb_, nv, -1).sum(axis=(0, 2))
    nvi = np.square(V_inv.view(float)).reshape(nb_, nv, -1).sum(axis=(0, 2))
    return lam, rho, np.swapaxes(D0, 1, 2), nv_, nvi
