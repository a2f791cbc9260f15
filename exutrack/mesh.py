"""Rail mesh and support layout along the track: pure numpy, no Exudyn.

Each bay, from one sleeper centre to the next, is meshed as half a pad zone
(``rail.pad_elements / 2`` elements), the free span (``rail.free_span_elements``
elements) and the next half pad zone.  The rail runs from the centre of the
first sleeper (x = 0) to the centre of the last one.

The pad springs of each sleeper are spread evenly over its pad zone (on rail
nodes for the Exudyn beam; anywhere for the linear formulation, which attaches
them through the shape functions).  At the two end sleepers only the half of
the zone on the rail exists; the ends are symmetry planes (rotation fixed), so
every item on the plane (a centre pad spring, the sleeper, its ballast) enters
with half its value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .params import Params


@dataclass(frozen=True)
class RailMesh:
    """Node positions of the rail and where the supports attach."""

    x: np.ndarray                #: rail node positions [m]
    sleeper_x: np.ndarray        #: sleeper centre positions [m]
    sleeper_node: np.ndarray     #: rail node above each sleeper centre
    spring_x: np.ndarray         #: position of each pad spring [m]
    spring_node: np.ndarray      #: rail node of each pad spring, -1 if between nodes
    spring_sleeper: np.ndarray   #: sleeper of each pad spring
    spring_weight: np.ndarray    #: share of kp/n and cp/n of each spring (1, or 0.5 at the ends)
    sleeper_weight: np.ndarray   #: 1, or 0.5 for the two end sleepers

    @property
    def n_nodes(self) -> int:
        return len(self.x)

    @property
    def n_elements(self) -> int:
        return len(self.x) - 1

    @property
    def element_length(self) -> np.ndarray:
        return np.diff(self.x)

    @property
    def length(self) -> float:
        return float(self.x[-1])

    @property
    def tributary_length(self) -> np.ndarray:
        """Rail length lumped at each node: half of each adjacent element [m]."""
        tributary = np.zeros(self.n_nodes)
        tributary[:-1] += self.element_length / 2
        tributary[1:] += self.element_length / 2
        return tributary

    def locate(self, x: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Element index and local coordinate xi in [0, 1] of positions ``x``."""
        x = np.asarray(x, float)
        e = np.clip(np.searchsorted(self.x, x, side="right") - 1, 0, self.n_elements - 1)
        xi = (x - self.x[e]) / (self.x[e + 1] - self.x[e])
        return e, xi

    def nearest_node(self, x: float) -> int:
        return int(np.argmin(np.abs(self.x - x)))

    def nearest_sleeper(self, x: float) -> int:
        """Nearest sleeper; at a mid-span, the one before."""
        return int(np.argmin(np.abs(self.sleeper_x - x + 1e-9)))


def bay_offsets(spacing: float, pad_length: float, pad_elements: int,
                free_elements: int) -> np.ndarray:
    """Node offsets within one bay, from the sleeper centre, without the last node [m]."""
    half = pad_length / 2
    n_half = pad_elements // 2
    first = np.linspace(0.0, half, n_half + 1)[:-1]
    free = np.linspace(half, spacing - half, free_elements + 1)[:-1]
    last = np.linspace(spacing - half, spacing, n_half + 1)[:-1]
    return np.concatenate([first, free, last])


def build_mesh(p: Params) -> RailMesh:
    """The rail mesh and the pad-spring layout of parameter tree ``p``."""
    s, n_sl = p.track.sleeper_spacing, p.n_sleepers
    offsets = bay_offsets(s, p.pad.length, p.rail.pad_elements, p.rail.free_span_elements)
    per_bay = len(offsets)
    x = np.concatenate([b * s + offsets for b in range(n_sl - 1)] + [[(n_sl - 1) * s]])
    sleeper_x = np.arange(n_sl) * s
    sleeper_node = np.arange(n_sl) * per_bay

    length = x[-1]
    n = p.pad.n_springs
    local = np.array([0.0]) if n == 1 else np.linspace(-p.pad.length / 2, p.pad.length / 2, n)
    xs, sleepers, weights = [], [], []
    for k, centre in enumerate(sleeper_x):
        for offset in local:
            xp = centre + offset
            if -1e-12 <= xp <= length + 1e-12:
                at_end = abs(xp) < 1e-12 or abs(xp - length) < 1e-12
                xs.append(min(max(xp, 0.0), length))
                sleepers.append(k)
                weights.append(0.5 if at_end else 1.0)
    spring_x = np.array(xs)
    nearest = np.abs(x[None, :] - spring_x[:, None]).argmin(axis=1)
    spring_node = np.where(np.abs(x[nearest] - spring_x) < 1e-9, nearest, -1)
    sleeper_weight = np.ones(n_sl)
    sleeper_weight[[0, -1]] = 0.5
    return RailMesh(x=x, sleeper_x=sleeper_x, sleeper_node=sleeper_node, spring_x=spring_x,
                    spring_node=spring_node, spring_sleeper=np.array(sleepers),
                    spring_weight=np.array(weights), sleeper_weight=sleeper_weight)
