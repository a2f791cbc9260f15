"""The run's time grid through Exudyn's step reductions (exutrack.time_grid).

A one-mass oscillator whose load is NaN on two chosen attempts makes Exudyn halve its
step twice (at t = 50 dt with a full step, at t = 51.5 dt with a half step).  Left to
itself, Exudyn doubles the step back at a time half a step off the grid and stays there to
the end; with :class:`TimeGrid` every grid point is reached and the run ends on full steps.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
import pytest
from exudyn.itemInterface import (
    LoadCoordinate,
    MarkerNodeCoordinate,
    Node1D,
    NodePointGround,
    ObjectConnectorCoordinateSpringDamper,
    ObjectMass1D,
)

from exutrack.time_grid import NEVER, TimeGrid

DT, N = 1e-3, 200
#: (time, step size) of the attempts whose Newton iteration fails
FAILS = ((50 * DT, DT), (51.5 * DT, DT / 2))


def _run(keep: bool) -> tuple[np.ndarray, TimeGrid]:
    """Times of the accepted steps of the oscillator, with or without TimeGrid."""
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()),
                                                coordinate=0))
    node = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.01]))
    mbs.AddObject(ObjectMass1D(nodeNumber=node, mass=1.0))
    marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
    mbs.AddObject(ObjectConnectorCoordinateSpringDamper(markerNumbers=[ground, marker],
                                                        stiffness=1e3, damping=1.0))
    solver = exu.MainSolverImplicitSecondOrder()

    def load(mbs, t, value):
        h = solver.it.currentStepSize
        failing = any(abs(t - tf) < 1e-9 and abs(h - hf) < 1e-12 for tf, hf in FAILS)
        return float("nan") if failing else 0.0
    mbs.AddLoad(LoadCoordinate(markerNumber=marker, load=0.0, loadUserFunction=load))
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ti = ss.timeIntegration
    ti.numberOfSteps, ti.endTime, ti.verboseMode = N, N * DT, 0
    if keep:
        ti.adaptiveStepRecoverySteps = NEVER
    grid, times = TimeGrid(DT), []

    def post(mbs, t):
        if keep:
            grid(solver, t)
        times.append(t)
        return True
    mbs.SetPostStepUserFunction(post)
    assert solver.SolveSystem(mbs, ss)
    return np.array(times), grid


def _grid_points(times: np.ndarray) -> set[int]:
    k = np.round(times / DT)
    return set(k[np.abs(times - k * DT) <= 1e-6 * DT].astype(int))


def test_exudyn_alone_leaves_the_grid():
    """The case TimeGrid is for: Exudyn's own recovery ends half a step off the grid."""
    times, _ = _run(keep=False)
    assert len(_grid_points(times)) < N // 2
    assert abs(times[-2] / DT % 1.0 - 0.5) < 1e-6


def test_time_grid_reaches_every_grid_point():
    """With TimeGrid: both reductions seen, every grid point 0..N reached, full steps again
    from 60 dt on (two reductions: 10 steps at dt/4, 10 at dt/2)."""
    times, grid = _run(keep=True)
    assert grid.reductions == 2
    assert _grid_points(times) == set(range(N + 1))
    late = times[times >= 60 * DT]
    np.testing.assert_allclose(np.diff(late), DT, rtol=1e-9)
    assert times[-1] == pytest.approx(N * DT, rel=1e-12)
