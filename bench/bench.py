"""Benchmarks of exutrack: time per step, Newton iterations, memory.

    python bench/bench.py run [--scene case1] [--t-end 0.52] [--set key=value ...]
    python bench/bench.py scaling [--sleepers 50 100 200 400] [--t-end 0.1] [--set ...]
    python bench/bench.py compare --a rail.formulation=beam --b rail.formulation=linear [--repeat 3]
                                  [--plain]   # ... and the plain solvers, each against them
    python bench/bench.py profile [--set rail.formulation=linear]
    python bench/bench.py baseline [--repeat 3]    # plain solvers, beam and linear side by side

Every measurement runs in its own process (so its peak RSS is its own) and prints DOF,
steps, CPU and wall time per simulated second, microseconds of CPU per step, Newton
iterations per step, peak RSS and the size of result.h5 (microseconds per step for the whole
run, set-up included, and for the time steps alone).  Absolute times on a shared
machine drift: ``compare`` runs two configurations alternately and reports the median
ratio, the figure that counts.  ``baseline`` runs the plain solver
(bench/plain_solver.py: Newmark, one banded Cholesky factorisation, the contact condensed to
an n_wheels x n_wheels problem) in both its variants, ``plain`` (the issue's baseline: its
time loop Python calling numpy and scipy per step) and ``plain-compiled`` (the same steps as
one compiled kernel: the floor), and the beam and linear formulations with Newmark's rule,
alternately, the order rotated each round, and reports each one's time-loop CPU per step
and the formulations' ratios to both plain solvers' of the same round; ``compare --plain``
adds the two plain solvers to every round of a comparison the same way.
``profile`` splits a step by Exudyn's own timers (residual evaluations, sparse solves,
Python user functions, ...).  The defaults are the
case-1 size of the issue: 100 sleepers at 0.545 m, 6 + 6 elements per bay, dt = 1.8e-5 s,
0.52 s simulated.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

CASE1_SIZE = ["track.n_sleepers=100", "rail.free_span_elements=6", "rail.pad_elements=6",
              "run.dt=1.8e-5"]

_CHILD = r"""
import json, os, resource, sys, tempfile, time
from exutrack.catalog import load
from exutrack.solve import simulate
scene, t_end, sets = sys.argv[1], float(sys.argv[2]), sys.argv[3:]
p, _ = load(scene, [*sets, f"run.t_end={t_end}"])
out = tempfile.mkdtemp()
wall, cpu = time.perf_counter(), time.process_time()
r = simulate(p, out=out)
wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
n = r.attrs["n_steps"]
print(json.dumps(dict(
    formulation=r.attrs["rail_formulation"], dof=int(r.attrs["n_dof"]), steps=int(n),
    simulated=t_end, cpu=cpu, wall=wall, us_per_step=1e6 * cpu / n,
    loop_us_per_step=1e6 * r.attrs["step_cpu_time"] / n,
    newton_per_step=r.attrs["newton_iterations"] / n,
    peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    result_mb=os.path.getsize(os.path.join(out, "result.h5")) / 2**20)))
"""


_PLAIN = r"""
import json, sys, time
sys.path.insert(0, sys.argv[1])
from bench.plain_solver import simulate_plain
from exutrack.catalog import load
variant, scene, t_end, sets = sys.argv[2], sys.argv[3], float(sys.argv[4]), sys.argv[5:]
p, _ = load(scene, [*sets, f"run.t_end={t_end}"])
timing = {}
wall, cpu = time.perf_counter(), time.process_time()
simulate_plain(p, timing, variant=variant)
wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
print(json.dumps(dict(formulation="plain", variant=variant, steps=p.n_steps, cpu=cpu, wall=wall,
                      us_per_step=1e6 * cpu / p.n_steps, setup_cpu=timing["setup_cpu_time"],
                      loop_us_per_step=1e6 * timing["step_cpu_time"] / p.n_steps)))
"""


_PROFILE = r"""
import json, sys
import exutrack.solve as S
from exutrack.catalog import load
from exutrack.model import build_model
scene, t_end, sets = sys.argv[1], float(sys.argv[2]), sys.argv[3:]
p, _ = load(scene, [*sets, f"run.t_end={t_end}"])
settings = S.solver_settings
def timed(p, n):
    ss = settings(p, n)
    ss.show.computationTime = True   # switches Exudyn's timers on
    return ss
S.solver_settings = timed
model = build_model(p)
ss = S.solver_settings(p, p.n_steps)
S.solve_static(model, ss)
r = S.run_dynamic(model, ss)
t = model.mbs.sys["dynamicSolver"].timer
n = r.attrs["n_steps"]
parts = dict(residual=t.ODE2RHS + t.reactionForces + t.AERHS + t.ODE1RHS,
             solve=t.newtonIncrement, factorization=t.factorization, jacobian=t.totalJacobian,
             integration_formula=t.integrationFormula, python=t.python)
parts["other"] = t.total - sum(parts.values())
print(json.dumps(dict(steps=n, newton=r.attrs["newton_iterations"] / n,
                      total=1e6 * t.total / n, **{k: 1e6 * v / n for k, v in parts.items()})))
"""


def profile(scene: str, t_end: float, sets: list[str]) -> None:
    """Exudyn's own timers for one run: where the time of a step goes."""
    out = subprocess.run([sys.executable, "-c", _PROFILE, scene, str(t_end), *sets],
                         capture_output=True, text=True, cwd=tempfile.gettempdir())
    if out.returncode:
        raise RuntimeError(out.stderr.strip().splitlines()[-1] if out.stderr else "failed")
    m = json.loads(out.stdout.strip().splitlines()[-1])
    evaluations = m["newton"] + 1
    print(f"{scene}: {m['steps']} steps, {m['newton']:.2f} Newton iterations per step; "
          f"Exudyn's solver {m['total']:.0f} us per step, of which")
    print(f"  residual evaluations  {m['residual']:7.1f} us ({evaluations:.2f} per step, "
          f"{m['residual'] / evaluations:.1f} us each)")
    print(f"  sparse solves         {m['solve']:7.1f} us ({m['newton']:.2f} per step, "
          f"{m['solve'] / m['newton']:.1f} us each)")
    for key in ("factorization", "jacobian", "integration_formula", "python", "other"):
        print(f"  {key.replace('_', ' '):21s} {m[key]:7.1f} us")


def measure(scene: str, t_end: float, sets: list[str]) -> dict:
    """One run in a child process; its figures."""
    out = subprocess.run([sys.executable, "-c", _CHILD, scene, str(t_end), *sets],
                         capture_output=True, text=True, cwd=tempfile.gettempdir())
    if out.returncode:
        raise RuntimeError(out.stderr.strip().splitlines()[-1] if out.stderr else "failed")
    return json.loads(out.stdout.strip().splitlines()[-1])


#: bench.py's names of the plain solver's variants (bench/plain_solver.py's ``variant``)
PLAIN_VARIANTS = {"plain": "numpy", "plain-compiled": "compiled"}


def measure_plain(scene: str, t_end: float, sets: list[str], variant: str = "numpy") -> dict:
    """The plain solver (bench/plain_solver.py) in a child process, its time loop
    ``variant`` ("numpy", the issue's baseline, or "compiled", the floor): its time-loop
    CPU."""
    from pathlib import Path

    root = str(Path(__file__).resolve().parents[1])
    out = subprocess.run([sys.executable, "-c", _PLAIN, root, variant, scene, str(t_end),
                          *sets],
                         capture_output=True, text=True, cwd=tempfile.gettempdir())
    if out.returncode:
        raise RuntimeError(out.stderr.strip().splitlines()[-1] if out.stderr else "failed")
    return json.loads(out.stdout.strip().splitlines()[-1])


def show(label: str, m: dict) -> None:
    print(f"{label}: rail {m['formulation']}, {m['dof']} DOF, {m['steps']} steps, "
          f"{m['simulated']:g} s simulated")
    print(f"  CPU  {m['cpu'] / m['simulated']:8.2f} s per simulated s  "
          f"({m['us_per_step']:.0f} us per step, {m['cpu']:.1f} s in all; time steps alone "
          f"{m['loop_us_per_step']:.0f} us per step)")
    print(f"  wall {m['wall'] / m['simulated']:8.2f} s per simulated s")
    print(f"  Newton iterations per step {m['newton_per_step']:.2f}; peak RSS "
          f"{m['peak_rss_mb']:.0f} MB; result.h5 {m['result_mb']:.1f} MB", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="mode", required=True)
    for name in ("run", "scaling", "compare", "profile", "baseline"):
        sp = sub.add_parser(name)
        sp.add_argument("--scene", default="case1")
        # the scaling series starts at 50 sleepers, whose track the vehicle crosses in 0.1 s
        sp.add_argument("--t-end", type=float, default=0.1 if name == "scaling" else 0.52,
                        help="simulated time [s]")
        sp.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE")
        if name == "scaling":
            sp.add_argument("--sleepers", type=int, nargs="+", default=[50, 100, 200, 400])
        if name == "compare":
            sp.add_argument("--a", action="append", default=[], metavar="KEY=VALUE")
            sp.add_argument("--b", action="append", default=[], metavar="KEY=VALUE")
            sp.add_argument("--plain", action="store_true",
                            help="also run the plain solver each round (Newmark, linear "
                                 "track), its numpy/scipy baseline and its compiled floor, "
                                 "and report A and B against both")
        if name in ("compare", "baseline"):
            sp.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    base = (CASE1_SIZE if args.scene == "case1" else []) + args.sets
    if args.mode == "run":
        show(args.scene, measure(args.scene, args.t_end, base))
    elif args.mode == "profile":
        profile(args.scene, args.t_end, base)
    elif args.mode == "baseline":
        baseline(args.scene, args.t_end, base, args.repeat)
    elif args.mode == "scaling":
        per_step = {}
        for n in args.sleepers:
            m = measure(args.scene, args.t_end, [*base, f"track.n_sleepers={n}"])
            show(f"{n} sleepers", m)
            per_step[n] = m["loop_us_per_step"]
        for i, a in enumerate(args.sleepers):
            for b in args.sleepers[i + 1:]:
                print(f"cost per time step {b}/{a} sleepers: {per_step[b] / per_step[a]:.2f} "
                      f"(linear growth: {b / a:.2f})")
    elif args.plain:
        alternate(args.scene, args.t_end, base, args.repeat,
                  {f"A {args.a}": [*base, *args.a], f"B {args.b}": [*base, *args.b]})
    else:
        ratios, loop_ratios = [], []
        for k in range(args.repeat):
            a = measure(args.scene, args.t_end, [*base, *args.a])
            b = measure(args.scene, args.t_end, [*base, *args.b])
            show(f"A {args.a} (round {k + 1})", a)
            show(f"B {args.b} (round {k + 1})", b)
            ratios.append(b["us_per_step"] / a["us_per_step"])
            loop_ratios.append(a["loop_us_per_step"] / b["loop_us_per_step"])
        print(f"median time-loop CPU-per-step ratio A/B over {args.repeat} rounds: "
              f"{statistics.median(loop_ratios):.3f} (all: "
              + ", ".join(f"{r:.3f}" for r in loop_ratios) + ")")
        print(f"median CPU-per-step ratio B/A over {args.repeat} rounds: "
              f"{statistics.median(ratios):.3f} (all: {', '.join(f'{r:.3f}' for r in ratios)})")


def baseline(scene: str, t_end: float, base: list[str], repeat: int) -> None:
    """The plain solvers, the beam and the linear formulation alternately, with Newmark's
    rule in all: time-loop CPU per step and its ratios to the plain solvers', per round."""
    sets = [*base, "solver.integrator=newmark"]
    alternate(scene, t_end, base, repeat,
              {form: [*sets, f"rail.formulation={form}"] for form in ("beam", "linear")})


def alternate(scene: str, t_end: float, base: list[str], repeat: int,
              runs: dict[str, list[str]]) -> dict[str, dict[str, list[float]]]:
    """The plain solver's two variants (on ``base``, linear track, Newmark; "plain" the
    numpy/scipy baseline, "plain-compiled" the compiled floor) and exutrack on each of
    ``runs`` (label: settings) in turn for ``repeat`` rounds, the order rotated each round
    so that a change of the machine's load falls on all alike.  Prints each run, then per
    label the time-loop CPU per step [us] and its ratios to each plain variant's of the same
    round (median and range) and the load averages; returns the ratios, reference (plain
    variant) -> label -> one per round."""
    plain_sets = [*base, "solver.integrator=newmark", "rail.formulation=linear"]
    labels = [*PLAIN_VARIANTS, *runs]
    loops = {label: [] for label in labels}
    ratios = {ref: {label: [] for label in labels if label != ref} for ref in PLAIN_VARIANTS}
    loads = [os.getloadavg()]
    for k in range(repeat):
        shift = k % len(labels)
        measured = {}
        for label in labels[shift:] + labels[:shift]:
            if label in PLAIN_VARIANTS:
                m = measure_plain(scene, t_end, plain_sets, PLAIN_VARIANTS[label])
                print(f"  {label} (round {k + 1}): {m['loop_us_per_step']:.0f} us per step "
                      f"(time steps alone; {m['us_per_step']:.0f} with its set-up of "
                      f"{m['setup_cpu']:.1f} s CPU)", flush=True)
            else:
                m = measure(scene, t_end, runs[label])
                show(f"  {label} (round {k + 1})", m)
            measured[label] = m["loop_us_per_step"]
            loops[label].append(m["loop_us_per_step"])
        for ref, of_ref in ratios.items():
            for label in of_ref:
                of_ref[label].append(measured[label] / measured[ref])
        loads.append(os.getloadavg())

    def spread(x: list[float], fmt: str) -> str:
        return (f"median {statistics.median(x):{fmt}} (range {min(x):{fmt}}-{max(x):{fmt}}; "
                f"all: {', '.join(f'{v:{fmt}}' for v in x)})")
    print(f"time-loop CPU per step [us], {repeat} rounds:")
    for label in labels:
        print(f"  {label:32s} {spread(loops[label], '.0f')}")
    for ref, of_ref in ratios.items():
        print(f"ratio to {ref} ({PLAIN_VARIANTS[ref]} time loop) of the same round:")
        for label, x in of_ref.items():
            print(f"  {label:32s} {spread(x, '.2f')}")
    print("load average (1, 5, 15 min) at the start and after each round: "
          + "; ".join(" ".join(f"{v:.2f}" for v in load) for load in loads))
    return ratios

if __name__ == "__main__":
    main()
