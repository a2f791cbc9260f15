"""The plain numpy/scipy solver (bench/plain_solver.py) as an oracle of the Exudyn model."""

import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from scipy.sparse.csgraph import reverse_cuthill_mckee

from exutrack import simulate

from conftest import short_case1

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from bench.plain_solver import (  # noqa: E402
    BETA,
    GAMMA,
    BandedCholesky,
    PlainModel,
    simulate_plain,
)

# The numpy loop (the baseline) and the compiled one (the floor) are the same arithmetic in
# other orders: their round-off differences grow through the lightly damped track, by about
# 1e-11 of the largest force per 100 steps on the corrugated run below (a relative 1e-15
# change of the initial state alone reaches 4e-11 after 1111 steps).  On 444 steps they
# agree within 1e-10; the bound is 1e-9.
AGREEMENT = 1e-9


@pytest.fixture(scope="module")
def corrugated():
    """Case 1's corrugation over 0.02 s (1111 steps), Newmark's rule in both solvers."""
    p = short_case1(t_end=0.02, **{"rail.formulation": "linear", "solver.integrator": "newmark",
                                   "irregularity.kind": "corrugation"})
    return p, simulate_plain(p)


def test_the_plain_solver_is_the_linear_formulation_to_round_off(corrugated):
    """Same matrices, same Hertz law, same integrator: the two differ only by how each step's
    equations are solved (a 4 x 4 condensed contact in both, to 1e-10), so to round-off:
    1e-6 of the static wheel load."""
    p, (t, force) = corrugated
    r = simulate(p)
    np.testing.assert_allclose(t, r.time, atol=1e-9 * p.run.dt)
    q0 = 9.81 * p.vehicle.static_wheel_load
    np.testing.assert_allclose(force, r.contact_force, rtol=0, atol=1e-6 * q0)
    assert np.ptp(force[0]) > 0.1 * q0   # the corrugation drives the contact


def test_the_plain_solver_agrees_with_the_beam_rail_to_its_discretisation(corrugated):
    """Exudyn's beam elements against exact Timoshenko elements on the same mesh: the
    amplitude of the wheels' dynamic force (rms about each wheel's mean, over all wheels)
    within 3 %, the tolerance of the two formulations' carrier amplitudes
    (test_linear_formulation).  Point by point they drift apart in phase (5 % rms of the
    1.35 kHz carrier after 0.02 s), and one wheel's rms over so short a run, start-up
    included, differs by up to 3.5 %: their rails' local stiffness differs by the elements'
    discretisation."""
    p, (_, force) = corrugated
    r = simulate(p.replace(**{"rail.formulation": "beam"}))

    def rms(f):
        return np.sqrt(((f - f.mean(axis=1, keepdims=True)) ** 2).mean())
    assert rms(force) == pytest.approx(rms(r.contact_force), rel=0.03)


def test_the_banded_factor_solves_the_effective_matrix_to_round_off(corrugated):
    """The reordered effective matrix is banded (half-bandwidth 8 with 6 + 6 elements per
    bay) and its banded Cholesky solve is a sparse LU's to 1e-12."""
    p, _ = corrugated
    m = PlainModel(p)
    h = p.run.dt
    s = (m.kt + GAMMA / (BETA * h) * m.ct + m.mt / (BETA * h * h)).tocsr()
    order = reverse_cuthill_mckee(s, symmetric_mode=True)
    chol = BandedCholesky(s[order][:, order])
    assert chol.bandwidth <= 8
    b = np.random.default_rng(1).standard_normal(s.shape[0])
    x = np.empty_like(b)
    x[order] = chol.solve(b[order])
    expected = spla.splu(s.tocsc()).solve(b)
    np.testing.assert_allclose(x, expected, rtol=0, atol=1e-12 * np.abs(expected).max())


def test_the_contact_schedule_is_the_geometry_of_each_step(corrugated):
    """The schedule computed once for all steps is the per-step geometry, bit for bit."""
    p, _ = corrugated
    m = PlainModel(p)
    rows = m.schedule(p.run.dt, p.n_steps)
    for k in (0, 1, 357, p.n_steps):
        for row, value in zip(rows, m.contact_geometry(k * p.run.dt)):
            np.testing.assert_array_equal(row[k], value)


def test_the_numpy_loop_is_the_compiled_loop_to_round_off():
    """The issue's baseline (a Python time loop calling numpy and scipy) and the compiled
    kernel: the same forces to 1e-9 of the largest, on 0.008 s of corrugation (444 steps,
    each wheel onto about eight new elements, so the S^-1 columns are renewed), and both
    time their loop alone."""
    p = short_case1(t_end=0.008,
                    **{"rail.formulation": "linear", "solver.integrator": "newmark",
                       "irregularity.kind": "corrugation"})
    timing = {}
    t, compiled = simulate_plain(p)
    t_numpy, loop = simulate_plain(p, timing, variant="numpy")
    np.testing.assert_array_equal(t, t_numpy)
    scale = np.abs(compiled).max()
    np.testing.assert_allclose(loop, compiled, rtol=0, atol=AGREEMENT * scale)
    assert np.ptp(compiled[0]) > 0.1 * scale   # the corrugation drives the contact
    assert timing["step_cpu_time"] > 0 and timing["setup_cpu_time"] > 0
    with pytest.raises(ValueError, match="variant"):
        simulate_plain(p, variant="fortran")
