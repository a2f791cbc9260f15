"""Formulation ``rail.formulation = "linear"``: the whole track as one linear superelement.

Rail, pads, sleepers, ballast and subgrade are linear, so they enter one
``ObjectGenericODE2`` with constant sparse mass, stiffness and damping matrices:

* the rail from exact two-node Timoshenko elements (interdependent
  interpolation, consistent mass with rotary inertia), (w, theta) per node on
  ``NodeGenericODE2`` nodes;
* each pad spring joins its sleeper to the rail at its own position through the
  element's shape functions, so pad springs need not sit on rail nodes;
* sleepers and ballast blocks one vertical coordinate each, with the ballast,
  shear and subgrade springs of :mod:`exutrack.substructure`;
* Rayleigh damping alpha M_rail + beta K_rail of the rail.

The rail ends are restrained as in :mod:`exutrack.rail` (rotation fixed).  A
``jacobianUserFunction`` returning nothing makes Exudyn use the constant K and
D instead of differentiating the object numerically.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
import scipy.sparse as sp
from exudyn.itemInterface import (
    CoordinateConstraint,
    MarkerNodeCoordinate,
    NodeGenericODE2,
    ObjectGenericODE2,
)

from . import timoshenko as tim
from .mesh import RailMesh
from .params import Params
from .rail import RailItems, RailSection
from .substructure import SubstructureItems, support_values


class _Assembler:
    """Sparse triplets of M, K, D over the superelement's coordinates."""

    def __init__(self, n: int):
        self.n = n
        self.parts = {"m": [], "k": [], "d": []}

    def add(self, which: str, dofs: np.ndarray, block: np.ndarray) -> None:
        """Blocks (n, k, k) on coordinates dofs (n, k); one block of (k, k) on (k,) too."""
        dofs = np.atleast_2d(dofs)
        block = np.asarray(block, float).reshape(dofs.shape + dofs.shape[-1:])
        rows = np.broadcast_to(dofs[:, :, None], block.shape)
        cols = np.broadcast_to(dofs[:, None, :], block.shape)
        self.parts[which].append((rows.ravel(), cols.ravel(), block.ravel()))

    def spring(self, dofs: np.ndarray, shape: np.ndarray, k, c) -> None:
        """Spring-dampers on the relative coordinates shape . q[dofs] (one per row)."""
        dofs, shape = np.atleast_2d(dofs), np.atleast_2d(shape)
        outer = shape[:, :, None] * shape[:, None, :]
        n = len(dofs)
        self.add("k", dofs, np.broadcast_to(k, (n,))[:, None, None] * outer)
        self.add("d", dofs, np.broadcast_to(c, (n,))[:, None, None] * outer)

    def matrix(self, which: str) -> sp.csr_matrix:
        if not self.parts[which]:
            return sp.csr_matrix((self.n, self.n))
        r, c, v = (np.concatenate(x) for x in zip(*self.parts[which]))
        m = sp.coo_matrix((v, (r, c)), shape=(self.n, self.n)).tocsr()
        m.sum_duplicates()
        m.eliminate_zeros()   # Exudyn's sparse triplets must not hold zeros
        return m


def track_matrices(p: Params, mesh: RailMesh, rail_elements: bool = True
                   ) -> tuple[sp.csr_matrix, sp.csr_matrix, sp.csr_matrix, int, np.ndarray]:
    """(M, K, D, n_rail, ballast_index) of the track superelement.

    Coordinates: rail (w0, theta0, w1, theta1, ...), then the sleepers, then the ballast
    blocks (absent when subgrade.stiffness = inf); ``ballast_index`` is -1 without them.
    Without ``rail_elements`` only the supports (pads, sleepers, ballast, subgrade).
    """
    sec = RailSection.of(p.rail)
    v = support_values(p)
    n_rail, n_sl = 2 * mesh.n_nodes, len(mesh.sleeper_x)
    n_bal = n_sl if v.ballast_dofs else 0
    a = _Assembler(n_rail + n_sl + n_bal)
    rail = _Assembler(n_rail)
    if rail_elements:   # the element matrices of each distinct length, on every element
        lengths, which = np.unique(mesh.element_length, return_inverse=True)
        ke = np.array([tim.stiffness_matrix(sec.ei, sec.kga, le) for le in lengths])[which]
        me = np.array([tim.mass_matrix(sec.rho_a, sec.rho_i, sec.ei, sec.kga, le)
                       for le in lengths])[which]
        dofs = 2 * np.arange(len(mesh.element_length))[:, None] + np.arange(4)
        for target in (a, rail):
            target.add("k", dofs, ke)
            target.add("m", dofs, me)
    if rail_elements and (p.rail.rayleigh_alpha or p.rail.rayleigh_beta):
        c_rail = p.rail.rayleigh_alpha * rail.matrix("m") + p.rail.rayleigh_beta * rail.matrix("k")
        c_rail = c_rail.tocoo()
        a.parts["d"].append((c_rail.row, c_rail.col, c_rail.data))
    sleeper0, ballast0 = n_rail, n_rail + n_sl
    for k, wt in enumerate(mesh.sleeper_weight):
        s = np.array([sleeper0 + k])
        a.add("m", s, [[wt * p.sleeper.mass]])
        if v.ballast_dofs:
            b = ballast0 + k
            a.add("m", np.array([b]), [[wt * v.mb]])
            a.spring(np.array([sleeper0 + k, b]), np.array([1.0, -1.0]), wt * v.kb, wt * v.cb)
            a.spring(np.array([b]), np.array([1.0]), wt * v.kf, wt * v.cf)
        else:
            a.spring(s, np.array([1.0]), wt * v.kb, wt * v.cb)
    for k in range(n_bal - 1):
        a.spring(np.array([ballast0 + k, ballast0 + k + 1]), np.array([1.0, -1.0]), v.kw, v.cw)
    e, xi = mesh.locate(mesh.spring_x)
    le = mesh.element_length[e]
    shapes = tim.displacement_shapes(xi, le, tim.shear_parameter(sec.ei, sec.kga, le))
    n, wt = p.pad.n_springs, mesh.spring_weight
    dofs = np.column_stack([2 * e[:, None] + np.arange(4), sleeper0 + mesh.spring_sleeper])
    a.spring(dofs, np.column_stack([shapes, -np.ones(len(e))]), wt * p.pad.stiffness / n,
             wt * p.pad.damping / n)
    return (a.matrix("m"), a.matrix("k"), a.matrix("d"), n_rail,
            np.arange(ballast0, ballast0 + n_bal) if n_bal else np.array([], int))


def _container(m: sp.csr_matrix) -> exu.MatrixContainer:
    mc = exu.MatrixContainer()
    mc.SetWithSparseMatrix(m)
    return mc


def add_linear_track(mbs: exu.MainSystem, p: Params, mesh: RailMesh,
                     ground_marker: int) -> tuple[RailItems, SubstructureItems, int]:
    """Add the track superelement; returns the rail and support handles and the object."""
    m, k, d, n_rail, ballast = track_matrices(p, mesh)
    rail_nodes = tuple(mbs.AddNode(NodeGenericODE2(numberOfODE2Coordinates=2,
                                                   referenceCoordinates=[0.0, 0.0],
                                                   initialCoordinates=[0.0, 0.0],
                                                   initialCoordinates_t=[0.0, 0.0]))
                       for _ in mesh.x)
    def scalar():
        return mbs.AddNode(NodeGenericODE2(numberOfODE2Coordinates=1, referenceCoordinates=[0.0],
                                           initialCoordinates=[0.0], initialCoordinates_t=[0.0]))
    sleeper_nodes = tuple(scalar() for _ in mesh.sleeper_x)
    ballast_nodes = tuple(scalar() for _ in ballast)
    obj = mbs.AddObject(ObjectGenericODE2(
        nodeNumbers=[*rail_nodes, *sleeper_nodes, *ballast_nodes], massMatrix=_container(m),
        stiffnessMatrix=_container(k), dampingMatrix=_container(d),
        jacobianUserFunction=_constant_jacobian))
    for node in (rail_nodes[0], rail_nodes[-1]):
        marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=1))
        mbs.AddObject(CoordinateConstraint(markerNumbers=[ground_marker, marker]))
    rail = RailItems("linear", rail_nodes, (obj,), w_coordinate=0, theta_coordinate=1)
    sub = SubstructureItems(sleeper_nodes, ballast_nodes, (), support_values(p))
    return rail, sub, obj


def _empty_matrix() -> exu.MatrixContainer:
    mc = exu.MatrixContainer()
    mc.Initialize(0, 0, useDenseMatrix=False)
    return mc


_NO_TERMS = _empty_matrix()


def _constant_jacobian(mbs, t, item, q, q_t, f_ode2, f_ode2_t):
    """No terms beyond the constant K and D, which Exudyn adds itself."""
    return _NO_TERMS
