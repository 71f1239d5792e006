"""Throughput of trinav.VecNavEnv stepped from Python with random actions.

    python python/scripts/bench_vec_env.py --envs 64 --steps 3000 --repeats 3

Env steps per second (environments x calls / wall time of the calls, actions drawn
beforehand) for each preset and mode; the best of `--repeats` runs is the figure least
disturbed by other load on the machine, the spread is printed too.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import trinav


def run(preset: str, envs: int, steps: int, copy: bool, parallel: str) -> float:
    v = trinav.VecNavEnv(envs, preset=preset, seed=1, copy=copy, parallel=parallel)
    v.reset()
    acts = np.random.default_rng(0).uniform(-1, 1, (steps, envs, 1)).astype(np.float32)
    for a in acts[:100]:  # warm-up (and the auto mode's serial probe)
        v.step(a)
    t0 = time.perf_counter()
    for a in acts:
        v.step(a)
    dt = time.perf_counter() - t0
    v.close()
    return envs * steps / dt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--envs", type=int, default=64)
    ap.add_argument("--steps", type=int, default=3000, help="calls per run (no-map); map runs use a tenth")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    results = []
    cases = [
        ("paper-nomap", False, "auto"),
        ("paper-nomap", True, "auto"),
        ("paper-standard", False, "auto"),
        ("paper-standard", False, "never"),
    ]
    for preset, copy, parallel in cases:
        steps = args.steps if preset == "paper-nomap" else max(50, args.steps // 10)
        runs = [run(preset, args.envs, steps, copy, parallel) for _ in range(args.repeats)]
        r = {"preset": preset, "envs": args.envs, "copy": copy, "parallel": parallel, "calls": steps,
             "best": max(runs), "median": float(np.median(runs)), "worst": min(runs)}
        results.append(r)
        if not args.json:
            print(f"{preset:15s} envs={args.envs} copy={copy!s:5s} parallel={parallel:6s} "
                  f"best {r['best']:>10,.0f}  median {r['median']:>10,.0f}  worst {r['worst']:>10,.0f} env steps/s")
    if args.json:
        print(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
