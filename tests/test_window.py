"""The moving window (``run.window``): the shift carries the integrator's state, the window
reproduces a full-length track, converges with its length, and refuses what it cannot carry.

Tolerances.  The window differs from a full-length track only by its ends: the rear end cuts
the deflected track behind the train once it moves, the front end brings in a bay at rest.
Away from those ends the difference in contact force is the issue's 0.5 % (of the mean
force).  It is compared band-limited below 2 kHz: the unfiltered force carries a step-rate
jitter where a wheel crosses the edge of a pad zone (the element length changes there, and
the contact damping sees the jump of the convective rate), whose single samples change by
up to 2 % for differences of 1e-4 in the track state; the 2 kHz band holds everything the
case-3 checks use.

Those single-sample differences are not the condensed contact's: case 3 over 0.2 s in a 60
sleeper window against its full-length track gives the same largest unfiltered difference,
1.47 % of the mean force on the front wheel, with ``solver.contact_condensation = true``
and ``false`` (Exudyn's own Newton contact), and 0.27 % band-limited in both.  Nor are they
the shift's: the largest samples fall with the front wheel at x mod 0.65 m = 0.085-0.092 m
(the pad zone's edge, pad.length / 2 = 0.085 m) or on the sleeper centre, 168-229 steps after
a shift (433 steps per bay), not at the shift.  They are the contact's sensitivity at the
pad-zone edges to the small difference of the track state (median 3e-5 of the force)
that the window's ends leave, present with either contact treatment.
"""

from __future__ import annotations

import warnings

import exudyn as exu
import numpy as np
import pytest
from exudyn.itemInterface import (
    MarkerNodeCoordinate,
    Node1D,
    NodePointGround,
    ObjectConnectorCoordinateSpringDamper,
    ObjectMass1D,
)

from exutrack import simulate
from exutrack.params import ParameterError, ParameterWarning
from exutrack.params.window import full_length_sleepers
from exutrack.postprocess.filters import lowpass
from exutrack.scenes import case3

FORCE_TOL = 5e-3      #: the issue's 0.5 % of the mean contact force, band-limited
BAND = 2000.0         #: [Hz] upper end of the compared band
SETTLE = 0.04         #: [s] left out at each end of the compared record (the filter's edges)


def _params(**changes):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterWarning)
        return case3.params().replace(**{"rail.formulation": "linear", "run.start_margin": 8.0,
                                         **changes})


# -- the shift on a tiny periodic system ------------------------------------------------------
def _oscillators(shift_at: int | None, perm: np.ndarray, newmark: bool) -> np.ndarray:
    """Six uncoupled oscillators; at step ``shift_at`` the state is permuted by ``perm`` with
    the compensation of :meth:`exutrack.window.Window.shift`.  Returns q after every step."""
    from exutrack.window import Window

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()),
                                                coordinate=0))
    for i in range(len(perm)):
        n = mbs.AddNode(Node1D(referenceCoordinates=[0.0], initialCoordinates=[0.01 * np.sin(i)],
                               initialVelocities=[0.3 * np.cos(2 * i)]))
        mbs.AddObject(ObjectMass1D(nodeNumber=n, mass=1.0))
        m = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=0))
        mbs.AddObject(ObjectConnectorCoordinateSpringDamper(markerNumbers=[ground, m],
                                                            stiffness=1e3, damping=1.0))
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ti = ss.timeIntegration
    ti.numberOfSteps, ti.endTime, ti.verboseMode = 200, 0.2, 0
    ti.generalizedAlpha.spectralRadius = 0.6
    ti.generalizedAlpha.useNewmark = newmark
    solver = exu.MainSolverImplicitSecondOrder()
    window = Window.__new__(Window)   # the shift alone, on a permutation of all coordinates
    window.dst, window.src = np.arange(len(perm)), perm.copy()
    window.incoming = np.zeros(len(perm), bool)
    window.held = np.array([], np.int64)
    window.newmark = newmark
    window.values = None   # a uniform track: no support values to carry
    window.model = type("M", (), {"mbs": mbs})()
    window.geometry = type("G", (), {"shifts": 0})()
    history = []

    def post(mbs, t):
        history.append(mbs.systemData.GetODE2Coordinates())
        if shift_at is not None and len(history) == shift_at + 1:
            window.shift(solver)
        return True
    mbs.SetPostStepUserFunction(post)
    solver.SolveSystem(mbs, ss)
    return np.array(history)


@pytest.mark.parametrize("newmark", [False, True])
def test_shift_carries_the_integrator_state(newmark):
    """A shift by zero changes nothing, bit for bit; a shift of a periodic system continues
    as the shifted run, to round-off (the algorithmic accelerations carried)."""
    n, at = 6, 100
    reference = _oscillators(None, np.arange(n), newmark)
    assert np.array_equal(_oscillators(at, np.arange(n), newmark), reference)
    perm = np.roll(np.arange(n), -1)
    shifted = _oscillators(at, perm, newmark)
    error = np.abs(shifted[at + 1:] - reference[at + 1:][:, perm]).max()
    assert error <= 1e-13 * np.abs(reference).max(), error


# -- the window against a full-length track ----------------------------------------------------
def _window_and_full(n_sleepers: int, t_end: float, **changes):
    pw = _params(**{"run.window": True, "track.n_sleepers": n_sleepers, "run.t_end": t_end,
                    **changes})
    pf = _params(**{"track.n_sleepers": full_length_sleepers(pw), "run.t_end": t_end,
                    **changes})
    return simulate(pw), simulate(pf)


def _force_error(rw, rf) -> np.ndarray:
    """Largest band-limited contact-force difference per wheel, relative to its mean force."""
    fw, ff = lowpass(rw.contact_force, rw.dt, BAND), lowpass(rf.contact_force, rf.dt, BAND)
    n = int(SETTLE / rw.dt)
    return (np.abs(fw - ff)[:, n:-n].max(axis=1) / np.abs(rf.contact_force).mean(axis=1))


@pytest.mark.parametrize("condensed", [True, False])
def test_window_matches_full_length_track(condensed):
    """Case 3 (linear rail) over 5 m in a 38 m window: 7 shifts; wheels at the same global x,
    the same irregularity, contact forces within 0.5 %; with the condensed contact and with
    Exudyn's own Newton iteration of it."""
    rw, rf = _window_and_full(60, 0.2, **{"solver.contact_condensation": condensed})
    assert rw.attrs["window"] and rw.attrs["window_shifts"] == 7
    np.testing.assert_allclose(rw.wheel_x, rf.wheel_x, atol=1e-9)
    np.testing.assert_allclose(rw.wheel_irregularity, rf.wheel_irregularity, atol=1e-12)
    error = _force_error(rw, rf)
    assert error.max() <= FORCE_TOL, f"window vs full track, per wheel: {error}"
    assert rw.attrs["n_dof"] < rf.attrs["n_dof"]


@pytest.mark.validation
def test_window_matches_full_length_track_over_many_shifts():
    """Over 32 m (1.3 s, 49 shifts) the window does not drift from the full-length track:
    every wheel within the 0.5 % band-limited (measured 0.34-0.43 %, the largest samples
    where the front wheels first meet them at 0.24 s, then as high, not higher)."""
    rw, rf = _window_and_full(60, 1.3)
    assert rw.attrs["window_shifts"] == 49
    error = _force_error(rw, rf)
    assert error.max() <= FORCE_TOL, f"window vs full track over 49 shifts: {error}"


def test_window_keeps_shifting_after_a_step_reduction():
    """Case 3 without the condensed contact halves a step at t = 0.652 s (Exudyn's Newton
    fails once); the run comes back onto its time grid (exutrack.time_grid) and the window
    keeps shifting: one shift per bay travelled to the end.  Before, the steps stayed half a
    step off the grid, the window stopped at 25 shifts and the front wheel ran off its end
    near 1.19 s."""
    t_end = 0.8
    p = _params(**{"run.window": True, "track.n_sleepers": 60, "run.t_end": t_end,
                   "solver.contact_condensation": False})
    r = simulate(p)
    assert r.attrs["step_reductions"] >= 1, "the run no longer reduces a step: not a test"
    bay = p.track.sleeper_spacing
    assert r.attrs["window_shifts"] == int(p.run.speed * t_end / bay) == 30


#: a stiffer stretch from 26 m (a 1.5 m ramp) to 43 m: the front wheel starts on its ramp at
#: 26.4 m, and the bays that enter the 38.35 m window during the run (38.35-42.9 m) lie in it
ZONE = {"x0": 26.0, "x1": 43.0, "ramp": 1.5, "ballast": {"stiffness": 3.0e8},
        "pad": {"stiffness": 5.0e8}}


def test_window_carries_zones():
    """Case 3 (linear rail) with a zone: the window's sleepers take the support values of the
    travelled track where they are after each shift (the entering bays the zone's, the
    shifted ones their own); contact forces within 0.5 % of the full-length track with the
    same zone."""
    zones = {"track.zones": [ZONE]}
    pw = _params(**{"run.window": True, "track.n_sleepers": 60, "run.t_end": 0.2, **zones})
    pf = _params(**{"track.n_sleepers": full_length_sleepers(pw), "run.t_end": 0.2, **zones})
    rw, rf = simulate(pw), simulate(pf)
    assert rw.attrs["window_shifts"] == rw.attrs["window_property_updates"] == 7
    np.testing.assert_allclose(rw.wheel_x, rf.wheel_x, atol=1e-9)
    error = _force_error(rw, rf)
    assert error.max() <= FORCE_TOL, f"window vs full track with a zone, per wheel: {error}"


#: change of the difference to the full-length track allowed between window lengths: a
#: tenth of the issue's tolerance (measured: 1.1e-4 from 50 to 80 sleepers)
CONVERGED = 0.1 * FORCE_TOL


@pytest.mark.validation
def test_window_length_convergence():
    """Window length (its front margin): from 50 to 80 sleepers (the front end 19.5 m further
    ahead of the front wheel) the difference to the full-length track changes by less than
    a tenth of the 0.5 % tolerance, and every length is within it.  The front end is
    converged at 50 sleepers: the remaining difference (measured 0.26-0.27 % at 50, 60 and
    80 sleepers, not falling with the length) does not come from it."""
    errors = [_force_error(*_window_and_full(n, 0.2)).max() for n in (50, 60, 80)]
    assert max(errors) <= FORCE_TOL, errors
    assert max(errors) - min(errors) <= CONVERGED, f"not converged in the window length: {errors}"


@pytest.mark.validation
def test_window_beam_rail():
    """The default beam rail in the window, against its full-length track."""
    pw = _params(**{"rail.formulation": "beam", "run.window": True, "track.n_sleepers": 60,
                    "run.t_end": 0.12})
    pf = pw.replace(**{"run.window": False, "track.n_sleepers": full_length_sleepers(pw)})
    error = _force_error(simulate(pw), simulate(pf))
    assert error.max() <= FORCE_TOL, error


# -- what the window refuses ---------------------------------------------------------------
@pytest.mark.parametrize("changes, key", [
    ({"run.t_end": None}, "run.t_end"),
    ({"rail.formulation": "modal"}, "rail.formulation"),
    ({"track.n_sleepers": 45}, "track.n_sleepers"),
    ({"run.track_self_weight": True}, "run.track_self_weight"),
    ({"output.sleeper_forces": True}, "output.sleeper_forces"),
    ({"solver.spectral_radius": 0.0}, "solver.spectral_radius"),
    ({"rail.formulation": "beam", "track.zones": [ZONE]}, "track.zones"),
    ({"track.zones": [{**ZONE, "spacing": 0.6}]}, "track.zones[0].spacing"),
    ({"track.zones": [{**ZONE, "gap": 1e-3}]}, "track.zones[0].gap"),
])
def test_window_refuses_what_it_cannot_carry(changes, key):
    base = {"run.window": True, "track.n_sleepers": 60, "run.t_end": 0.1}
    with pytest.raises(ParameterError) as info:
        _params(**{**base, **changes})
    assert info.value.key == key
    assert "run.window" in str(info.value)
