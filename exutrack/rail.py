"""The rail as Exudyn items.

Formulation ``"beam"``: ``ObjectBeamGeometricallyExact2D`` elements (shear
deformable, Timoshenko-like) on ``NodeRigidBody2D`` nodes (x, w, theta).  The
axial stiffness is scaled by ``rail.axial_stiffness_factor`` (default 0.01):
axial and vertical motion are uncoupled to first order, so the vertical model
does not depend on it, while the true EA, about 1e10 N/m per element, leaves a
round-off floor on Newton's residual.  The axial modes are uncoupled from the
vertical ones (the linearised analyses drop the axial coordinates).

Rail ends: both ends sit on the centre of an end sleeper, where the rotation
and the axial displacement are fixed.  That is the condition of a plane of
symmetry, as if the track continued beyond the end as its mirror image.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    CoordinateConstraint,
    MarkerNodeCoordinate,
    NodeRigidBody2D,
    ObjectBeamGeometricallyExact2D,
    ObjectConnectorCoordinateSpringDamper,
)

from .mesh import RailMesh
from .params import RailParams


@dataclass(frozen=True)
class RailSection:
    """Section properties derived from ``rail.*`` [SI]."""

    ei: float      #: bending stiffness [N m^2]
    kga: float     #: shear stiffness kappa G A [N]
    ea: float      #: axial stiffness used, EA times the factor [N]
    rho_a: float   #: mass per length [kg/m]
    rho_i: float   #: rotary inertia per length [kg m]

    @classmethod
    def of(cls, r: RailParams) -> RailSection:
        rho = r.mass_per_length / r.area
        return cls(ei=r.youngs_modulus * r.second_moment,
                   kga=r.shear_coefficient * r.shear_modulus_value * r.area,
                   ea=r.youngs_modulus * r.area * r.axial_stiffness_factor,
                   rho_a=r.mass_per_length,
                   rho_i=rho * r.second_moment if r.rotary_inertia else 0.0)


@dataclass(frozen=True)
class RailItems:
    """Exudyn indices of the rail."""

    formulation: str
    nodes: tuple[int, ...]        #: one node per mesh node
    elements: tuple[int, ...]
    w_coordinate: int             #: index of the deflection within a node's coordinates
    theta_coordinate: int         #: index of the rotation within a node's coordinates

    def marker(self, mbs: exu.MainSystem, node: int, rotation: bool = False) -> int:
        """A coordinate marker on the deflection (or rotation) of mesh node ``node``."""
        c = self.theta_coordinate if rotation else self.w_coordinate
        return mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=self.nodes[node], coordinate=c))

    def ode2_indices(self, mbs: exu.MainSystem) -> tuple[np.ndarray, np.ndarray]:
        """Global ODE2 indices of (w, theta) of every mesh node; after Assemble()."""
        ltg = np.array([mbs.systemData.GetNodeLTGODE2(n) for n in self.nodes])
        return ltg[:, self.w_coordinate], ltg[:, self.theta_coordinate]

    def axial_indices(self, mbs: exu.MainSystem) -> np.ndarray:
        """Global ODE2 indices of the axial coordinates (none for a formulation without)."""
        if self.formulation != "beam":
            return np.array([], int)
        return np.array([mbs.systemData.GetNodeLTGODE2(n)[0] for n in self.nodes])


def add_rail(mbs: exu.MainSystem, r: RailParams, mesh: RailMesh, ground_marker: int) -> RailItems:
    """Add the Exudyn beam rail along ``mesh``, its ends restrained."""
    sec = RailSection.of(r)
    nodes = tuple(mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[x, 0.0, 0.0]))
                  for x in mesh.x)
    elements = tuple(add_beam_element(mbs, r, nodes[i], nodes[i + 1], le)
                     for i, le in enumerate(mesh.element_length))
    for node in (nodes[0], nodes[-1]):
        for c in (0, 2):
            m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=c))
            mbs.AddObject(CoordinateConstraint(markerNumbers=[ground_marker, m]))
    items = RailItems("beam", nodes, elements, w_coordinate=1, theta_coordinate=2)
    if r.rayleigh_alpha > 0:
        add_mass_damping(mbs, items, mesh, r.rayleigh_alpha * sec.rho_a, ground_marker)
    return items


def add_beam_element(mbs: exu.MainSystem, r: RailParams, node0: int, node1: int,
                     length: float) -> int:
    """One ``ObjectBeamGeometricallyExact2D`` of the rail between two nodes."""
    sec, beta = RailSection.of(r), r.rayleigh_beta
    return mbs.AddObject(ObjectBeamGeometricallyExact2D(
        nodeNumbers=[node0, node1], length=float(length), massPerLength=sec.rho_a,
        crossSectionInertia=sec.rho_i, bendingStiffness=sec.ei, axialStiffness=sec.ea,
        shearStiffness=sec.kga, bendingDamping=beta * sec.ei, axialDamping=beta * sec.ea,
        shearDamping=beta * sec.kga))


def add_mass_damping(mbs: exu.MainSystem, rail: RailItems, mesh: RailMesh,
                     c_per_length: float, ground_marker: int) -> None:
    """Mass-proportional damping lumped at the nodes: a damper to ground of c * tributary length."""
    for i, length in enumerate(mesh.tributary_length):
        mbs.AddObject(ObjectConnectorCoordinateSpringDamper(
            markerNumbers=[ground_marker, rail.marker(mbs, i)], stiffness=0.0,
            damping=c_per_length * length))
