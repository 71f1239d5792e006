"""Stable-Baselines3 PPO on trinav.SB3VecNavEnv beside `trinav train` (the Rust PPO), same
preset, seeds, budget and settings (the paper's, SPEC 9), both evaluated by the same Rust
runner on the same suite instances.

Needs stable-baselines3 and torch (python/requirements-sb3.txt); see
scripts/sb3-compare.sh, which makes the virtual environment and runs this.

    python python/scripts/sb3_compare.py --preset paper-nomap --seeds 1,2,3 --steps 250000 \
        --out out/sb3-compare

Writes OUT/trinav-s{seed}/ and OUT/sb3-s{seed}/ (checkpoints), OUT/episodes.csv (every
evaluated episode), OUT/summary.json and OUT/summary.md (success per cell and learner,
mean and spread over seeds, wall times).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="paper-nomap")
    # The comparison in BENCHMARKS.md was measured on the dense suite's worlds.
    ap.add_argument("--suite", default="dense", help="suite of training and evaluation worlds")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--steps", type=int, default=250_000)
    ap.add_argument("--out", default="out/sb3-compare")
    ap.add_argument("--sizes", default="5,20")
    ap.add_argument("--levels", default="low,moderate,high")
    ap.add_argument("--layouts", type=int, default=48, help="layout seeds per cell (4 targets each)")
    ap.add_argument("--torch-threads", type=int, default=1)
    args = ap.parse_args()

    import torch
    import stable_baselines3
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    import trinav
    from trinav.sb3 import SB3VecNavEnv, export_sb3_policy

    torch.set_num_threads(args.torch_threads)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    seeds = [int(s) for s in args.seeds.split(",")]
    ppo = trinav.preset_config(args.preset)["ppo"]
    wall: dict[str, dict[int, float]] = {"trinav": {}, "sb3": {}}
    dirs: dict[str, dict[int, str]] = {"trinav": {}, "sb3": {}}
    for seed in seeds:
        d = out / f"trinav-s{seed}"
        last = d / "checkpoints" / "last"
        if not (last / "model.json").exists():
            t0 = time.perf_counter()
            trinav.train(args.preset, seed=seed, steps=args.steps, out=str(d), eval_freq=0, suite=args.suite)
            wall["trinav"][seed] = time.perf_counter() - t0
            (d / "wall_s.txt").write_text(f"{wall['trinav'][seed]:.1f}\n")
        else:
            wall["trinav"][seed] = float((d / "wall_s.txt").read_text())
        dirs["trinav"][seed] = str(last)
        print(f"trinav seed {seed}: {wall['trinav'][seed]:.1f} s", flush=True)

        d = out / f"sb3-s{seed}"
        if not (d / "model.json").exists():
            venv = SB3VecNavEnv(ppo["n_envs"], preset=args.preset, suite=args.suite, seed=seed)
            venv = VecNormalize(venv, norm_obs=True, norm_reward=True, clip_obs=ppo["clip_obs"],
                                clip_reward=ppo["clip_reward"], gamma=ppo["gamma"], epsilon=ppo["norm_epsilon"])
            lr = ppo["learning_rate"]
            model = PPO(
                "MlpPolicy", venv, learning_rate=lambda f: lr * f, n_steps=ppo["n_steps"],
                batch_size=ppo["batch_size"], n_epochs=ppo["n_epochs"], gamma=ppo["gamma"],
                gae_lambda=ppo["gae_lambda"], clip_range=ppo["clip_range"], ent_coef=ppo["ent_coef"],
                vf_coef=ppo["vf_coef"], max_grad_norm=ppo["max_grad_norm"], normalize_advantage=True,
                policy_kwargs=dict(net_arch=dict(pi=ppo["net_arch"]["pi"], vf=ppo["net_arch"]["vf"]),
                                   activation_fn=torch.nn.Tanh, log_std_init=ppo["log_std_init"], ortho_init=True),
                seed=seed, device="cpu", verbose=0,
            )
            t0 = time.perf_counter()
            model.learn(total_timesteps=args.steps)
            w = time.perf_counter() - t0
            export_sb3_policy(model, venv, str(d), args.preset, suite=args.suite)
            (d / "wall_s.txt").write_text(f"{w:.1f}\n")
        wall["sb3"][seed] = float((d / "wall_s.txt").read_text())
        dirs["sb3"][seed] = str(d)
        print(f"sb3 seed {seed}: {wall['sb3'][seed]:.1f} s", flush=True)

    methods = [f"policy:{dirs[k][s]}" for k in ("trinav", "sb3") for s in seeds]
    t0 = time.perf_counter()
    rows = trinav.evaluate(methods, sizes=[int(s) for s in args.sizes.split(",")], levels=args.levels.split(","),
                           layouts=args.layouts, suite=args.suite, out=str(out / "eval"))
    print(f"evaluated {len(rows)} episodes in {time.perf_counter() - t0:.1f} s", flush=True)
    import pandas as pd

    df = pd.DataFrame(rows)
    df["learner"] = df["method"].map(lambda m: "sb3" if "/sb3-s" in m else "trinav")
    df["seed"] = df["method"].map(lambda m: int(m.split("-s")[-1].split("/")[0]))
    df.to_csv(out / "episodes.csv", index=False)
    per = df.groupby(["size", "level", "learner", "seed"])["success"].mean().mul(100).reset_index()
    summary = {"preset": args.preset, "steps": args.steps, "seeds": seeds, "episodes_per_cell": 4 * args.layouts,
               "wall_s": wall, "sb3_version": stable_baselines3.__version__, "torch_version": torch.__version__,
               "torch_threads": args.torch_threads, "cells": []}
    lines = [f"| cell | trinav success % (per seed) | SB3 success % (per seed) | trinav mean ± sd | SB3 mean ± sd |",
             "|---|---|---|---|---|"]
    order = {"none": 0, "low": 1, "moderate": 2, "high": 3}
    for (size, level), g in sorted(per.groupby(["size", "level"]), key=lambda kv: (kv[0][0], order[kv[0][1]])):
        cell = {"size": int(size), "level": level}
        for learner in ("trinav", "sb3"):
            v = g[g.learner == learner].sort_values("seed")["success"].tolist()
            cell[learner] = v
        summary["cells"].append(cell)

        def ms(v: list[float]) -> str:
            return f"{statistics.mean(v):.1f} ± {statistics.stdev(v) if len(v) > 1 else 0.0:.1f}"

        lines.append(f"| {size} x {size} {level} | {', '.join(f'{x:.1f}' for x in cell['trinav'])} | "
                     f"{', '.join(f'{x:.1f}' for x in cell['sb3'])} | {ms(cell['trinav'])} | {ms(cell['sb3'])} |")
    tw, sw = list(wall["trinav"].values()), list(wall["sb3"].values())
    lines.append("")
    lines.append(f"Wall time per seed ({args.steps} steps): trinav {statistics.mean(tw):.1f} s "
                 f"({', '.join(f'{x:.0f}' for x in tw)}), SB3 {statistics.mean(sw):.1f} s "
                 f"({', '.join(f'{x:.0f}' for x in sw)}); SB3 {stable_baselines3.__version__}, torch "
                 f"{torch.__version__}, {args.torch_threads} torch thread(s).")
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
