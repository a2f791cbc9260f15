"""Long runs in a moving window (``run.window``): cost per metre travelled and peak memory.

    python bench/long_run.py [--distance 2000] [--short 64] [--sleepers 60] [--set key=value ...]

Case 3 (ALn668 at 90 km/h on an FRA class 1 profile) runs twice in the same window,
over ``--short`` metres and over ``--distance`` metres, each in its own process (so that
its peak RSS is its own), writing result.h5 to a temporary folder.  Printed per run: DOF,
steps, wall time, CPU, CPU per simulated metre (set-up included and time loop alone),
steps per second, peak RSS and the size of result.h5; then the ratio of the CPU per metre
of the long run to the short run's (the issue's target: within 1.2) and the long run's
peak RSS (target: at most 1 GB).  Absolute times on a shared machine drift; the ratio is
the figure that counts.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

_CHILD = r"""
import json, os, resource, sys, tempfile, time, warnings
warnings.simplefilter("ignore")
from exutrack.catalog import load
from exutrack.solve import simulate
distance, sets = float(sys.argv[1]), sys.argv[2:]
speed = load("case3", [s for s in sets if s.startswith("run.speed")])[0].run.speed
p, _ = load("case3", [*sets, f"run.t_end={distance / speed!r}"])
out = tempfile.mkdtemp()
wall, cpu = time.perf_counter(), time.process_time()
r = simulate(p, out=out)
wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
size = os.path.getsize(os.path.join(out, "result.h5"))
print(json.dumps(dict(distance=distance, n_dof=r.attrs["n_dof"], n_steps=r.attrs["n_steps"],
                      shifts=r.attrs.get("window_shifts", 0), wall=wall, cpu=cpu,
                      reductions=r.attrs.get("step_reductions", 0),
                      loop_cpu=r.attrs["step_cpu_time"],
                      rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                      h5_mb=size / 2**20,
                      x_end=float(r.wheel_x[0, -1]))))
"""


def measure(distance: float, sets: list[str]) -> dict:
    """One run in a child process; its figures."""
    out = subprocess.run([sys.executable, "-c", _CHILD, str(distance), *sets],
                         capture_output=True, text=True)
    if out.returncode:   # the child's own error, not only its exit status
        raise SystemExit(f"the {distance:g} m run failed (exit {out.returncode}):\n"
                         + "\n".join(out.stderr.strip().splitlines()[-15:]))
    return json.loads(out.stdout.strip().splitlines()[-1])


def report(m: dict) -> str:
    d = m["distance"]
    return (f"{d:8.0f} m  {m['n_dof']:5d} DOF  {m['n_steps']:8d} steps  {m['shifts']:5d} shifts"
            f"  {m['reductions']:3d} reduced steps"
            f"  wall {m['wall']:8.1f} s  CPU {m['cpu']:8.1f} s  CPU/m {m['cpu'] / d:6.3f} s"
            f"  (loop {m['loop_cpu'] / d:6.3f} s)  {m['n_steps'] / m['wall']:7.0f} steps/s"
            f"  peak RSS {m['rss_mb']:7.1f} MB  result.h5 {m['h5_mb']:7.1f} MB")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--distance", type=float, default=2000.0, help="long run [m]")
    ap.add_argument("--short", type=float, default=64.0, help="short run [m]")
    ap.add_argument("--sleepers", type=int, default=60, help="window length in sleepers")
    ap.add_argument("--set", action="append", default=[], help="key=value")
    a = ap.parse_args(argv)
    sets = ["run.window=true", f"track.n_sleepers={a.sleepers}", "run.start_margin=8",
            "rail.formulation=linear", *a.set]
    print("case 3 in a moving window:", " ".join(sets))
    short = measure(a.short, sets)
    print(report(short), flush=True)
    long = measure(a.distance, sets)
    print(report(long))
    ratio = (long["cpu"] / long["distance"]) / (short["cpu"] / short["distance"])
    loop = (long["loop_cpu"] / long["distance"]) / (short["loop_cpu"] / short["distance"])
    print(f"CPU per metre, {a.distance:g} m / {a.short:g} m: {ratio:.3f} (time loop {loop:.3f}; "
          f"target <= 1.2); peak RSS {long['rss_mb']:.0f} MB (target <= 1024 MB)")


if __name__ == "__main__":
    main()
