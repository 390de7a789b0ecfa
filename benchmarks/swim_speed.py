"""How fast the manta swims in the computer: 10 s of free swimming at 500 Hz, real-time factor.

    python benchmarks/swim_speed.py [--duration 10] [--rate 500] [--integrator heun]
        [--model blade|normal] [--json]

Scenario 2's gait (the CPG, k = 0.4) on both fins, the blade-element water on the fins
(``--model normal``: the normal-force strips), the
hull's added mass, drag and buoyancy. Timed apart:

- the gait: both fins' loops solved over one period and their joint rates from the closure;
- the run: the floating-base integration (two evaluations per step with Heun's method: CRBA,
  RNEA, both fins' water loads, the hull; the stage's without the records, the kinetic energy
  and the joints' torques);
- the baseline, in the same run: CRBA and RNEA alone on the floating model at the same steps
  (the multibody's bare cost), and the ratio of the run to it.

The real-time factor is wall time over simulated time (target: at most 1, i.e. 10 s of swimming
in at most 10 s on one core); wall and process CPU times are both printed, with the load
average, because the machine may be shared.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np
import pinocchio as pin

from fin_kinematics.dynamics.cycles import cpg_cycles
from fin_kinematics.robot import load_robot
from fin_kinematics.swim.gait import Gait, prescribe
from fin_kinematics.swim.swimmer import Swimmer
from fin_kinematics.swim.blade_water import BladeWater
from fin_kinematics.swim.water import StripWater


def _timed(f):
    w, c = time.perf_counter(), time.process_time()
    out = f()
    return out, time.perf_counter() - w, time.process_time() - c


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--rate", type=float, default=500.0)
    p.add_argument("--integrator", choices=("heun", "euler"), default="heun")
    p.add_argument("--model", choices=("blade", "normal"), default="blade")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    robot = load_robot()
    swimmer = Swimmer(robot, (BladeWater if args.model == "blade" else StripWater)(robot))
    gait = Gait(cpg_cycles(0.15, np.radians(60), np.radians(25), 1,
                           int(round(args.rate / 0.15))), k=0.4)
    fins, gw, gc = _timed(lambda: prescribe(robot, swimmer.model, gait, args.rate,
                                            args.duration))
    run, rw, rc = _timed(lambda: swimmer.run(gait, args.duration, args.rate,
                                             integrator=args.integrator, fins=fins))
    steps = run.t.size - 1
    evals = steps * (2 if args.integrator == "heun" else 1)
    ff, d = swimmer.floating, swimmer.floating.createData()
    q0 = pin.neutral(ff)

    def baseline():
        for i in range(evals):
            j = fins.row(i // (2 if args.integrator == "heun" else 1))
            q = np.concatenate([q0[:7], fins.q[j]])
            v = np.concatenate([np.zeros(6), fins.v[j]])
            pin.crba(ff, d, q)
            pin.rnea(ff, d, q, v, np.concatenate([np.zeros(6), fins.a[j]]))

    _, bw, bc = _timed(baseline)
    sim = float(run.t[-1])
    out = {"simulated_s": sim, "steps": steps, "step_s": run.step, "integrator": args.integrator,
           "model": args.model,
           "gait_wall_s": gw, "gait_cpu_s": gc, "run_wall_s": rw, "run_cpu_s": rc,
           "real_time_factor_wall": (gw + rw) / sim, "real_time_factor_cpu": (gc + rc) / sim,
           "per_step_cpu_ms": 1000 * rc / steps, "baseline_cpu_s": bc,
           "run_over_baseline_cpu": rc / bc if bc > 0 else None,
           "load_average": os.getloadavg()[0]}
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    print(f"{sim:g} s of swimming at {1 / run.step:.4g} Hz ({steps} steps, {args.integrator}); "
          f"load average {out['load_average']:.1f}")
    print(f"gait (both loops, one period): {gw:.2f} s wall, {gc:.2f} s CPU")
    print(f"run: {rw:.2f} s wall, {rc:.2f} s CPU ({out['per_step_cpu_ms']:.3f} ms CPU per step)")
    print(f"real-time factor {out['real_time_factor_wall']:.2f} wall, "
          f"{out['real_time_factor_cpu']:.2f} CPU (target <= 1)")
    print(f"baseline (CRBA + RNEA alone, same evaluations): {bc:.2f} s CPU; the run costs "
          f"{out['run_over_baseline_cpu']:.1f} x it")
    return 0


if __name__ == "__main__":
    sys.exit(main())
