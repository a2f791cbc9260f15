"""The contact condensed into Exudyn's Newton update (exutrack.condensation)."""

import numpy as np
import pytest
import scipy.sparse as sp

from exutrack import simulate
from exutrack.condensation import Condensation
from exutrack.model import build_model
from exutrack.solve import run_dynamic, solve_static, solver_settings

from conftest import case1_track, short_case1

CORRUGATION = {"irregularity.kind": "corrugation", "irregularity.wavelength": 0.033,
               "irregularity.amplitude": 25e-6}


def reference(p):
    """The same run solved by Exudyn's Newton with the contact tangent, relTol 1e-8."""
    return simulate(p.replace(**{"solver.contact_condensation": False, "solver.rel_tol": 1e-8}))


@pytest.mark.parametrize("form", ["linear", "beam"])
def test_condensed_run_is_the_converged_newton_solution(form):
    """Corrugated case-1 track: the condensed run, one Newton iteration per step, gives the
    forces of a fully converged (relTol 1e-8) run to 0.01 N of 50-100 kN: the condensation
    is exact for a linear track, up to the round-off of the LU solves."""
    p = short_case1(n_sleepers=46, t_end=0.01, **{"rail.formulation": form, **CORRUGATION})
    fast, ref = simulate(p), reference(p)
    assert fast.attrs["newton_iterations"] == fast.attrs["n_steps"]
    assert np.abs(fast.contact_force - ref.contact_force).max() < 0.01
    assert np.abs(fast.contact_approach - ref.contact_approach).max() < 1e-10


@pytest.mark.parametrize("form", ["linear", "beam"])
def test_condensation_with_rail_rayleigh_damping(form):
    """Rayleigh damping of the rail (the beam's element damping and nodal mass dampers)
    enters the assembled J too: the run is the converged one to 0.01 N."""
    p = short_case1(n_sleepers=46, t_end=0.003, **{
        "rail.formulation": form, "rail.rayleigh_alpha": 5.0, "rail.rayleigh_beta": 1e-5,
        **CORRUGATION})
    fast, ref = simulate(p), reference(p)
    assert fast.attrs["newton_iterations"] == fast.attrs["n_steps"]
    assert np.abs(fast.contact_force - ref.contact_force).max() < 0.01


def test_wheel_on_a_rail_ends_element():
    """A wheel on the first element loads the held end rotation, whose reaction the
    condensed update leaves to Exudyn's Newton iterations: the run then agrees with the
    converged one to Newton's relative tolerance (1e-4 of the ~50 kN force, 5 N)."""
    p = short_case1(n_sleepers=46, t_end=0.002, **{"rail.formulation": "linear",
                                                   "run.start_margin": 0.01, **CORRUGATION})
    fast, ref = simulate(p), reference(p)
    assert fast.wheel_x[-1, 0] < p.track.sleeper_spacing / 6   # on the first element
    tolerance = p.solver.rel_tol * ref.contact_force.max()
    assert np.abs(fast.contact_force - ref.contact_force).max() < tolerance


def test_condensation_with_contact_damping_loss_of_contact_and_two_vehicles():
    """ch > 0 (the damper's convective rate), a rough rail that unloads the wheels (14 % of
    the time), and eight wheels of two vehicles coupled through one track: still the
    converged solution.  (Rougher still, Newton with the contact tangent has to cut the
    step at the impacts, where the condensed run does not: the two then differ by the
    time step, not by the solver.)"""
    p = short_case1(n_sleepers=90, t_end=0.01, **{
        "rail.formulation": "linear", "contact.ch": 3e5, "irregularity.kind": "corrugation",
        "irregularity.wavelength": 0.05, "irregularity.amplitude": 7e-5,
        "train.vehicles": ("zhang2012_candidate", "zhang2012_candidate"), "train.gaps": (3.0,)})
    fast, ref = simulate(p), reference(p)
    assert fast.contact_force.shape[0] == 8
    assert (fast.contact_force == 0).any(), "the test needs a loss of contact"
    assert np.abs(fast.contact_force - ref.contact_force).max() < 0.01


@pytest.mark.parametrize("form, tolerance", [("linear", 1e-12), ("beam", 1e-8)])
def test_assembled_matrix_is_exudyns_newton_matrix(form, tolerance):
    """The J assembled from the rail's elements, the supports and the vehicles alone is,
    coordinate for coordinate, the Newton matrix Exudyn factorizes: to round-off for the
    linear rail; for the beam, whose J Exudyn takes at the static state, to the geometric
    terms of the static slope squared (about 1e-8)."""
    p = short_case1(n_sleepers=46, t_end=2e-4, **{"rail.formulation": form})
    model = build_model(p)
    ss = solver_settings(p, p.n_steps)
    solve_static(model, ss)
    run_dynamic(model, ss)
    solver = model.mbs.sys["dynamicSolver"]
    c = Condensation(model)
    c.refresh(solver)
    exudyn = solver.GetSystemJacobian()[np.ix_(c.space, c.space)]
    ours = sp.block_diag([c.s * (c.beta_prime * m + c.gamma_prime * d + k)
                          for m, k, d in c.blocks]).toarray()
    assert np.abs(ours - exudyn).max() <= tolerance * np.abs(exudyn).max()


def test_step_size_change_refactorizes():
    """A new step size (Exudyn's step reduction) gives a new J: columns are solved again."""
    model = build_model(case1_track(**{"track.n_sleepers": 46, "rail.formulation": "linear"}))
    c = Condensation(model)

    class It:
        currentStepSize, newtonJacobiCount = 1e-5, 1

    class Solver:
        it, newmarkBeta, newmarkGamma, alphaM, alphaF = It(), 0.25, 0.5, 0.0, 0.0

    c.refresh(Solver)
    first = c.lu
    c.refresh(Solver)
    assert c.lu is first
    Solver.it.currentStepSize = 5e-6
    c.refresh(Solver)
    assert c.lu is not first and c.step == 5e-6 and c.stale.all()
