"""Reliability: bad input, solver failure, interruption, reproducibility, convergence."""

import math
import os
import signal
import subprocess
import sys
import time
import warnings

import h5py
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from exutrack import ParameterError, Params, Result, SolverFailure, simulate
from exutrack.model import excitation
from exutrack.params import SECTIONS, ParameterWarning

from conftest import short_case1

# (key, bad value) across every parameter group; each must fail with the key in the message
BAD_INPUTS = [
    ("run.speed", 0.0), ("run.speed", -10.0), ("run.speed", math.inf), ("run.dt", 0.0),
    ("run.dt", "fast"), ("run.t_end", -1.0), ("run.gravity", -9.81), ("run.start_margin", -1.0),
    ("vehicle.car_body_mass", -1.0), ("vehicle.bogie_mass", 0.0), ("vehicle.wheel_mass", math.nan),
    ("vehicle.primary_stiffness", 0.0), ("vehicle.secondary_damping", -5.0),
    ("vehicle.wheel_radius", 2.0), ("vehicle.wheelbase", -2.4), ("vehicle.bogie_spacing", 1.0),
    ("track.n_sleepers", 2), ("track.n_sleepers", 10.5), ("track.sleeper_spacing", 0.0),
    ("rail.youngs_modulus", -2e11), ("rail.second_moment", 0.0), ("rail.area", math.nan),
    ("rail.shear_coefficient", 1.5), ("rail.mass_per_length", 0.0), ("rail.pad_elements", 7),
    ("rail.free_span_elements", 0), ("rail.formulation", "fem"), ("rail.rayleigh_beta", -1e-5),
    ("pad.n_springs", 0), ("pad.n_springs", 5), ("pad.length", 0.0), ("pad.length", 0.6),
    ("pad.stiffness", -1e8), ("pad.damping", -1.0), ("sleeper.mass", 0.0),
    ("ballast.stiffness", 0.0), ("ballast.model", "pyramid"), ("ballast.stress_angle_deg", 90.0),
    ("ballast.shear_fraction", -0.3), ("subgrade.stiffness", 0.0), ("subgrade.damping", -1.0),
    ("contact.kh", 0.0), ("contact.ch", -1.0), ("contact.interpolation", "quadratic"),
    ("irregularity.kind", "fra+corugation"), ("irregularity.track_class", 7),
    ("irregularity.track_class", 0), ("irregularity.wavelength", -0.03),
    ("irregularity.wavelength_min", -1.0), ("irregularity.n_terms", 0),
    ("irregularity.amplitude", -1e-6), ("irregularity.seed", -1),
    ("wheel_defect.kind", "dent"), ("wheel_defect.length", 0.0), ("wheel_defect.wheels", (5,)),
    ("output.probes", (1e3,)), ("output.every", 0), ("solver.spectral_radius", 1.5),
    ("solver.rel_tol", 0.0), ("solver.integrator", "euler"), ("solver.max_iterations", 0),
]


@pytest.mark.parametrize("key, value", BAD_INPUTS, ids=[f"{k}={v!r}" for k, v in BAD_INPUTS])
def test_bad_input_is_rejected_by_name(key, value):
    with pytest.raises(ParameterError) as err:
        Params().replace(**{key: value})
    assert key in str(err.value)


def test_combinations_of_values_are_rejected_by_name():
    cases = [({"irregularity.wavelength_min": 10.0, "irregularity.wavelength_max": 1.0},
              "irregularity.wavelength_min"),
             ({"irregularity.kind": "profile"}, "irregularity.file"),
             ({"wheel_defect.kind": "polygon"}, "wheel_defect.harmonics"),
             ({"irregularity.omega_lower": 12.0}, "irregularity.omega_lower"),
             ({"ballast.model": "zhai", "ballast.contact_length": 0.2,
               "ballast.contact_width": 0.3}, "ballast.contact_length"),
             ({"irregularity.kind": "corrugation", "run.dt": 2e-4}, "run.dt")]
    for changes, key in cases:
        with pytest.raises(ParameterError, match=key.replace(".", r"\.")):
            Params().replace(**changes)


def test_coarse_time_step_warns_below_20_and_can_be_forced():
    with pytest.warns(ParameterWarning, match="20"):
        Params().replace(**{"irregularity.kind": "corrugation", "run.dt": 1e-4})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ParameterWarning)
        p = Params().replace(**{"irregularity.kind": "corrugation", "run.dt": 2e-4,
                                "run.allow_coarse_dt": True})
    assert p.run.dt == 2e-4


def _numeric_fields():
    from dataclasses import fields
    out = []
    for name, cls in SECTIONS.items():
        for f in fields(cls):
            if f.metadata["low"] is not None and f.metadata["choices"] is None \
                    and f.type in ("float", "int", "float | None", "int | None"):
                out.append((f"{name}.{f.name}", f.metadata["low"], f.metadata["low_open"]))
    return out


NUMERIC = _numeric_fields()


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(NUMERIC), st.floats(min_value=1e-9, max_value=1e9))
def test_random_values_below_the_range_are_rejected_by_name(field, below):
    """Any value under a field's lower bound (or NaN) is refused, naming the field."""
    key, low, low_open = field
    # strictly below even where ``below`` vanishes in the round-off of a large bound (1e9 Pa)
    under = min(low - below, math.nextafter(low, -math.inf))
    for value in (under, math.nan):
        with pytest.raises(ParameterError) as err:
            Params().replace(**{key: value})
        assert key in str(err.value)


@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n_springs=st.sampled_from([1, 2, 4, 7]), speed=st.floats(10.0, 60.0),
       kp=st.floats(5e7, 5e8), ch=st.floats(0.0, 2e5),
       formulation=st.sampled_from(["beam", "linear"]))
def test_random_valid_small_configurations_simulate_to_finite_results(n_springs, speed, kp, ch,
                                                                      formulation):
    p = short_case1(n_sleepers=45, t_end=0.004, **{
        "pad.n_springs": n_springs, "run.speed": speed, "pad.stiffness": kp, "contact.ch": ch,
        "rail.formulation": formulation, "irregularity.kind": "corrugation",
        "irregularity.wavelength": 0.05})
    r = simulate(p)
    assert r.complete
    for a in (r.contact_force, r.rail_acceleration, r.sleeper_acceleration, r.wheel_displacement):
        assert np.all(np.isfinite(a))


def test_a_diverging_run_stops_with_a_reason_and_a_readable_partial_file(tmp_path):
    """An absurd time step, forced: the run stops, says when and where, keeps its samples."""
    p = short_case1(t_end=0.1, **{"run.dt": 4e-3, "run.allow_coarse_dt": True,
                                  "irregularity.kind": "corrugation",
                                  "irregularity.amplitude": 3e-3, "irregularity.wavelength": 0.4,
                                  "solver.max_contact_force": 2e5})
    with pytest.warns(ParameterWarning):
        p = p.replace(**{"run.speed": 44.4})
    with pytest.raises(SolverFailure) as err:
        simulate(p, out=tmp_path)
    msg = str(err.value)
    assert "t = " in msg and "wheels at x" in msg and "Likely cause" in msg
    r = Result.load(tmp_path / "result.h5")
    assert not r.complete and r.attrs["failure"] == msg
    assert 0 < len(r.time) < p.n_steps + 1
    assert np.all(np.isfinite(r.contact_force))


def test_an_error_in_a_user_function_is_named_in_the_failure(monkeypatch):
    """Exudyn reports a failed Python user function as "check your Python code!" only: the
    failure names the exception and the stage instead (the samples before it are kept)."""
    from exutrack import contact_items

    move_to = contact_items.WheelRailContact.move_to

    def failing(self, t):
        if self.solver is not None and t > 0.002:   # in the time loop
            raise FloatingPointError("a NaN in the geometry")
        return move_to(self, t)
    monkeypatch.setattr(contact_items.WheelRailContact, "move_to", failing)
    with pytest.raises(SolverFailure) as err:
        simulate(short_case1(t_end=0.004))
    assert ("FloatingPointError in moving the contact points: a NaN in the geometry"
            in str(err.value))
    assert 0.0019 < err.value.result.time[-1] <= 0.002


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_mid_run_leaves_a_readable_partial_file(tmp_path, signum):
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "exutrack.cli", "run", "case1", "--no-progress",
           "--set", "track.n_sleepers=60", "--set", "run.t_end=0.2", "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline:   # wait until the time loop runs (the static start is done)
        time.sleep(1.0)
        if proc.poll() is not None:
            break
        if _in_time_loop(proc.pid):
            break
    time.sleep(2.0)
    proc.send_signal(signum)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    with h5py.File(out / "result.h5") as f:
        assert not bool(f.attrs["complete"])
        assert "interrupted" in f.attrs["failure"]
        assert 1 < f["time"].shape[0] < 0.2 / 1.8e-5
    assert not list(out.glob("*.tmp"))


def _in_time_loop(pid: int) -> bool:
    """The run has started its time loop once it has used a few seconds of CPU."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().split()
        return (int(fields[13]) + int(fields[14])) / os.sysconf("SC_CLK_TCK") > 4.0
    except OSError:
        return False


def test_same_seed_gives_identical_arrays_and_another_seed_differs():
    base = short_case1(t_end=0.01, **{"irregularity.kind": "fra", "irregularity.track_class": 5,
                                      "irregularity.wavelength_min": 0.5,
                                      "irregularity.wavelength_max": 20.0})
    a, b = simulate(base), simulate(base)
    np.testing.assert_array_equal(a.contact_force, b.contact_force)
    np.testing.assert_array_equal(a.rail_acceleration, b.rail_acceleration)
    x = np.linspace(0, 20, 2001)
    other = base.replace(**{"irregularity.seed": 1})
    eta0, eta1 = excitation(base).rail(x), excitation(other).rail(x)
    assert np.all(eta0 == excitation(base).rail(x))
    assert np.abs(eta0 - eta1).max() > 0.1 * np.abs(eta0).max()
    assert a.attrs["seed"] == 0 and "git_revision" in a.attrs and a.attrs["numpy_version"]


def test_time_integration_converges_at_second_order():
    """Generalized-alpha is second order: the largest error of the front wheel's displacement
    over 0.02 s, against a dt = 2.5e-6 s reference, for dt = 4e-5, 2e-5 and 1e-5 s falls with
    an observed order (log-log fit) of 2 +- 0.3.  A smooth excitation (0.3 m corrugation at
    30 m/s, 100 Hz).  The displacement is the integrator's state; the contact force, which
    also carries the element-passing ripple, converges more slowly."""
    def wheel_y(dt):
        p = short_case1(t_end=0.02, **{"run.dt": dt, "run.speed": 30.0,
                                       "rail.formulation": "linear",
                                       "irregularity.kind": "corrugation",
                                       "irregularity.wavelength": 0.3,
                                       "irregularity.amplitude": 2e-5,
                                       "solver.rel_tol": 1e-10, "solver.abs_tol": 1e-12,
                                       "solver.spectral_radius": 0.8})
        return simulate(p).wheel_displacement[0]

    ref_dt, dts = 2.5e-6, [4e-5, 2e-5, 1e-5]
    ref = wheel_y(ref_dt)
    errors = [np.abs(wheel_y(dt) - ref[::int(round(dt / ref_dt))]).max() for dt in dts]
    order = np.polyfit(np.log(dts), np.log(errors), 1)[0]
    assert order == pytest.approx(2.0, abs=0.3), (errors, order)
