"""The run's time grid t = k dt, kept through Exudyn's step reductions.

Exudyn halves a step whose Newton iteration fails and, after ten good steps, doubles the
step size again.  After an odd number of halved steps every later step then ends half a step
off the grid: the contact geometry is no longer read from its plan (each step computes it
again), the recorder interpolates the whole record, and the moving window, which shifts on
grid steps, stops shifting until the train runs off its front end.

:class:`TimeGrid` takes the doubling over from Exudyn (whose own is switched off in
:func:`exutrack.solve.solver_settings`, :data:`NEVER`) and never lets a step pass the next
grid point: a step that would is shortened to end on it.  Reduced steps still fall between
grid points (and are recorded there), but every grid point is reached exactly.
"""

from __future__ import annotations

import math

from .contact import ON_GRID

#: Good steps at a reduced size before it is doubled (Exudyn's adaptiveStepRecoverySteps)
RECOVERY_STEPS = 10
#: Newton plus discontinuous iterations of a step below which it counts as good (Exudyn's)
GOOD_ITERATIONS = 6
#: Exudyn's adaptiveStepRecoverySteps while TimeGrid does the recovery: never
NEVER = 2**30


class TimeGrid:
    """The next step size, set after each accepted step (call it before anything that reads
    the next step's size, such as the window's shift)."""

    def __init__(self, dt: float):
        self.dt = dt
        self.target = dt     #: step size aimed at: dt, or a reduced size recovering [s]
        self.set = dt        #: step size this object set for the step just done [s]
        self.calm = 0        #: good steps since the last reduction or doubling
        self.reductions = 0  #: steps Exudyn reduced
        self.t = 0.0         #: time of the last accepted step [s]

    def __call__(self, solver, t: float) -> None:
        dt, done = self.dt, t - self.t
        self.t = t
        k = math.floor(t / dt + ON_GRID)
        if (self.target == dt and abs(done - dt) <= ON_GRID * dt
                and abs(t - k * dt) <= ON_GRID * dt):
            return   # the usual step: full size, onto the grid (no call into the solver)
        it = solver.it
        h = it.currentStepSize
        if h < self.set * (1.0 - 1e-9):   # Exudyn reduced the step just done
            self.target, self.calm = h, 0
            self.reductions += 1
        elif it.newtonSteps + it.discontinuousIteration < GOOD_ITERATIONS:
            self.calm += 1
        if self.calm >= RECOVERY_STEPS and self.target < dt:
            self.target, self.calm = min(dt, 2.0 * self.target), 0
        gap = (k + 1) * dt - t   # to the next grid point
        self.set = min(self.target, gap)
        it.currentStepSize = self.set
