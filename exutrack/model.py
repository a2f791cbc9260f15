"""Build the coupled vehicle/track system in Exudyn from a parameter tree."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.itemInterface import LoadCoordinate, MarkerNodeCoordinate, NodePointGround

from .contact import Excitation, WheelRailContact, hertz_coefficient
from .irregularity import rail_profile
from .mesh import RailMesh, build_mesh
from .params import Params
from .rail import RailItems, RailSection, add_rail
from .substructure import SubstructureItems, add_substructure
from .track_linear import add_linear_track
from .vehicle import VehicleItems, add_vehicle
from .wheel_defects import wheel_profiles


@dataclass(frozen=True)
class CoordinateMap:
    """Global ODE2 indices of the physical coordinates, known after Assemble()."""

    rail_w: np.ndarray
    rail_theta: np.ndarray
    sleeper: np.ndarray
    ballast: np.ndarray      #: empty without ballast DOFs
    wheel: np.ndarray
    body: np.ndarray         #: (3 n_vehicles, 3): x, y, pitch of car body, bogie 1, bogie 2, ...


@dataclass
class Track:
    """The track alone, as Exudyn items in a system (for statics, modes and receptances)."""

    params: Params
    system_container: exu.SystemContainer
    mbs: exu.MainSystem
    mesh: RailMesh
    rail: RailItems
    substructure: SubstructureItems
    ground_marker: int


@dataclass
class Model:
    """An assembled Exudyn system of vehicle and track, and the handles to its parts."""

    params: Params
    system_container: exu.SystemContainer
    mbs: exu.MainSystem
    mesh: RailMesh
    vehicles: tuple[VehicleItems, ...]
    rail: RailItems
    substructure: SubstructureItems
    contact: WheelRailContact
    coords: CoordinateMap
    kh: np.ndarray           #: Hertz coefficient of every wheel [N/m^1.5]

    @property
    def n_dof(self) -> int:
        """Degrees of freedom: ODE2 coordinates minus the constraints."""
        return len(self.mbs.systemData.GetODE2Coordinates()) - self.n_constraints

    @property
    def n_constraints(self) -> int:
        return len(self.mbs.systemData.GetAECoordinates())

    @property
    def vehicle_weight(self) -> float:
        """Weight of all vehicles carried by the modelled rail [N]."""
        return self.params.run.gravity * sum(v.car_body_mass + 2 * v.bogie_mass + 4 * v.wheel_mass
                                             for v in self.params.vehicles)


def excitation(p: Params) -> Excitation:
    """The rail irregularity and the wheel defects of ``p``."""
    irr = dataclasses.replace(p.irregularity.resolved(p.run.speed), ramp_length=0.0)
    n_wheels = 4 * len(p.vehicles)
    wheels = []
    for i, v in enumerate(p.vehicles):   # each vehicle's wheels with its own radius
        wheels += wheel_profiles(p.wheel_defect, v.wheel_radius, n_wheels)[4 * i:4 * i + 4]
    return Excitation(rail=rail_profile(irr, p.track_length), wheels=tuple(wheels),
                      ramp_length=p.irregularity.ramp_length)


def build_track(p: Params) -> Track:
    """Rail, pads, sleepers, ballast and subgrade of ``p`` in a new system (not assembled)."""
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddNode(NodePointGround())
    ground_marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    mesh = build_mesh(p)
    if p.rail.formulation == "linear":
        rail, sub, _ = add_linear_track(mbs, p, mesh, ground_marker)
    else:
        rail = add_rail(mbs, p.rail, mesh, ground_marker)
        sub = add_substructure(mbs, p, mesh, rail, ground_marker)
    if p.run.track_self_weight:
        add_track_weight(mbs, p, mesh, rail, sub)
    return Track(p, sc, mbs, mesh, rail, sub, ground_marker)


def build_model(p: Params) -> Model:
    """Create and assemble the Exudyn system of ``p``: track, vehicle and contact."""
    track = build_track(p)
    mbs, mesh, rail, sub = track.mbs, track.mesh, track.rail, track.substructure
    starts = p.wheel_start_positions
    vehicles = tuple(add_vehicle(mbs, v, track.ground_marker, starts[4 * i], p.run.gravity)
                     for i, v in enumerate(p.vehicles))
    kh = np.array([p.contact.kh if p.contact.kh is not None else hertz_coefficient(v.wheel_radius)
                   for v in p.vehicles for _ in range(4)])
    contact = WheelRailContact(mbs, mesh, rail, RailSection.of(p.rail),
                               sum((v.wheel_markers for v in vehicles), ()),
                               sum((v.wheel_nodes for v in vehicles), ()),
                               sum((v.wheel_x0 for v in vehicles), ()), p.run.speed, kh,
                               p.contact.ch, excitation(p), p.contact.interpolation,
                               p.contact.local_compliance)
    mbs.Assemble()
    contact.bind()
    rail_w, rail_theta = rail.ode2_indices(mbs)
    ltg = mbs.systemData.GetNodeLTGODE2
    coords = CoordinateMap(
        rail_w=rail_w, rail_theta=rail_theta,
        sleeper=np.array([ltg(n)[0] for n in sub.sleeper_nodes]),
        ballast=np.array([ltg(n)[0] for n in sub.ballast_nodes], dtype=int),
        wheel=np.array([ltg(n)[0] for v in vehicles for n in v.wheel_nodes]),
        body=np.array([ltg(n) for v in vehicles for n in v.body_nodes]))
    return Model(p, track.system_container, mbs, mesh, vehicles, rail, sub, contact, coords, kh)


def add_track_weight(mbs: exu.MainSystem, p: Params, mesh: RailMesh, rail: RailItems,
                     sub: SubstructureItems) -> None:
    """Self-weight of rail (lumped at the nodes), sleepers and ballast blocks, as nodal loads."""
    g = p.run.gravity
    for i, length in enumerate(mesh.tributary_length):
        mbs.AddLoad(LoadCoordinate(markerNumber=rail.marker(mbs, i),
                                   load=-g * p.rail.mass_per_length * length))
    masses = [(n, wt * p.sleeper.mass) for n, wt in zip(sub.sleeper_nodes, mesh.sleeper_weight)]
    masses += [(n, wt * sub.values.mb) for n, wt in zip(sub.ballast_nodes, mesh.sleeper_weight)]
    for node, m in masses:
        marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
        mbs.AddLoad(LoadCoordinate(markerNumber=marker, load=-g * m))
