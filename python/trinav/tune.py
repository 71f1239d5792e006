"""Seed and ablation sweeps of the Rust PPO trainer as Ray Tune trials.

    python -m trinav.tune --preset paper-nomap --seeds 1,2,3,4 --steps 300000 \\
        --grid reward.c1=0.1,0.8 --grid ppo.ent_coef=0.0,0.01 --name sweep --storage ~/ray_results

Every trial is one ``trinav.train`` run (a preset, a seed, and overrides of its
``NavEnvConfig`` fields, ``env.``-free dotted keys such as ``reward.c1``, or of its
``PpoConfig`` fields, prefixed ``ppo.``). It reports the SB3-named metrics
(``time/total_timesteps``, ``rollout/ep_rew_mean``, ``train/approx_kl``, ...) after every
update and hands Tune the trainer's ``last`` checkpoint every ``--checkpoint-every``
updates, so a trial that fails (a lost node, a killed worker) restarts from its last
checkpoint and continues exactly where it was (``--max-failures``), and ``--resume``
continues an interrupted experiment from its storage directory.

``--address`` chooses the Ray instance: ``local`` (default: start one in this process,
``--num-cpus`` CPUs), ``auto`` (the cluster this machine belongs to, after ``ray start``),
``HOST:PORT`` (a head node's GCS address) or ``ray://HOST:10001`` (a remote cluster's
client port). On a cluster, ``--storage``
must be a directory every node can write (a shared file system, or ``s3://...``) so
checkpoints survive the node that wrote them. See docs/python.md.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any, Optional, Sequence

import trinav

__all__ = ["trainable", "param_space", "run", "main"]

#: Config keys the trainable reads itself; every other key is an override.
_OWN_KEYS = ("preset", "suite", "seed", "steps", "eval_freq", "eval_episodes", "checkpoint_every", "fail_after_updates")


def _split_overrides(config: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    env: dict[str, Any] = {}
    ppo: dict[str, Any] = {}
    for k, v in config.items():
        if k in _OWN_KEYS:
            continue
        if k.startswith("ppo."):
            ppo[k[len("ppo."):]] = v
        elif k.startswith("env."):
            env[k[len("env."):]] = v
        else:
            env[k] = v
    return env, ppo


def trainable(config: dict[str, Any]) -> None:
    """A Tune function trainable: one ``trinav.train`` run, resumed from Tune's checkpoint.

    ``config``: ``preset``, ``seed``, ``steps`` (required), ``suite``, ``eval_freq``,
    ``eval_episodes``, ``checkpoint_every`` (updates between checkpoints handed to Tune,
    default 1), and overrides (dotted ``NavEnvConfig`` keys, ``ppo.``-prefixed
    ``PpoConfig`` keys). ``fail_after_updates`` (tests only) raises once after that many
    updates of a fresh start, to exercise the restart from a checkpoint.
    """
    from ray import tune

    env_over, ppo_over = _split_overrides(config)
    work = Path(tempfile.mkdtemp(prefix="trinav-trial-"))
    out = work / "run"
    resume: Optional[str] = None
    restored = tune.get_checkpoint()
    if restored is not None:
        with restored.as_directory() as d:
            shutil.copytree(d, work / "resume")
        resume = str(work / "resume")
    every = max(1, int(config.get("checkpoint_every", 1)))
    fail_after = config.get("fail_after_updates") if restored is None else None
    count = {"n": 0}

    def report(metrics: dict[str, Any]) -> bool:
        count["n"] += 1
        metrics = dict(metrics)
        metrics["resumed"] = resume is not None
        last = out / "checkpoints" / "last"
        if count["n"] % every == 0 and last.is_dir():
            # Tune copies the directory into the experiment's storage before returning.
            tune.report(metrics, checkpoint=tune.Checkpoint.from_directory(str(last)))
        else:
            tune.report(metrics)
        if fail_after is not None and count["n"] >= int(fail_after):
            raise RuntimeError(f"injected failure after {count['n']} updates (fail_after_updates)")
        return True

    try:
        trinav.train(
            config["preset"],
            seed=int(config["seed"]),
            steps=int(config["steps"]),
            out=str(out),
            suite=config.get("suite", "paper"),
            env_overrides=env_over or None,
            ppo_overrides=(ppo_over or None) if resume is None else None,
            resume=resume,
            eval_freq=config.get("eval_freq"),
            eval_episodes=config.get("eval_episodes"),
            callback=report,
        )
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _parse_value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def param_space(
    preset: str,
    seeds: Sequence[int],
    steps: int,
    grid: Optional[dict[str, Sequence[Any]]] = None,
    suite: str = "paper",
    eval_freq: Optional[int] = None,
    eval_episodes: Optional[int] = None,
    checkpoint_every: int = 1,
) -> dict[str, Any]:
    """Tune's ``param_space``: every seed x every combination of the grid values.

    The overrides are checked here (one ``trinav.preset_config`` call per combination),
    so a misspelt field fails before any trial starts.
    """
    from ray import tune

    grid = dict(grid or {})
    for combo in itertools.product(*grid.values()) if grid else [()]:
        env_over, ppo_over = _split_overrides(dict(zip(grid.keys(), combo)))
        trinav.preset_config(preset, suite, env_over or None, ppo_over or None)
    space: dict[str, Any] = {
        "preset": preset,
        "suite": suite,
        "steps": int(steps),
        "seed": tune.grid_search([int(s) for s in seeds]),
        "checkpoint_every": int(checkpoint_every),
    }
    if eval_freq is not None:
        space["eval_freq"] = int(eval_freq)
    if eval_episodes is not None:
        space["eval_episodes"] = int(eval_episodes)
    for k, values in grid.items():
        space[k] = tune.grid_search(list(values))
    return space


def _init_ray(address: str, num_cpus: Optional[int]) -> None:
    import ray

    if ray.is_initialized():
        return
    if address == "local":
        ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
    else:
        ray.init(address=address, log_to_driver=False)


def run(
    space: dict[str, Any],
    name: str,
    storage: str,
    address: str = "local",
    num_cpus: Optional[int] = None,
    cpus_per_trial: float = 1.0,
    max_failures: int = 2,
    max_concurrent: int = 0,
    resume: bool = False,
    metric: str = "rollout/ep_rew_mean",
):
    """Runs (or, with ``resume``, continues) the sweep; returns Tune's ``ResultGrid``."""
    from ray import tune

    _init_ray(address, num_cpus)
    storage = storage if "://" in storage else str(Path(storage).expanduser().resolve())
    wrapped = tune.with_resources(trainable, {"cpu": cpus_per_trial})
    exp = f"{storage.rstrip('/')}/{name}"
    if resume and tune.Tuner.can_restore(exp):
        tuner = tune.Tuner.restore(exp, wrapped, resume_unfinished=True, resume_errored=True)
    else:
        tuner = tune.Tuner(
            wrapped,
            param_space=space,
            tune_config=tune.TuneConfig(max_concurrent_trials=max_concurrent or None),
            run_config=tune.RunConfig(
                name=name,
                storage_path=storage,
                failure_config=tune.FailureConfig(max_failures=max_failures),
                checkpoint_config=tune.CheckpointConfig(num_to_keep=2),
                verbose=1,
            ),
        )
    results = tuner.fit()
    return results


def _grid_arg(items: Sequence[str]) -> dict[str, list[Any]]:
    grid: dict[str, list[Any]] = {}
    for item in items:
        if "=" not in item:
            raise SystemExit(f"--grid {item!r}: expected FIELD=V1,V2,... (e.g. reward.c1=0.1,0.8)")
        k, vals = item.split("=", 1)
        grid[k.strip()] = [_parse_value(v) for v in vals.split(",") if v != ""]
    return grid


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m trinav.tune", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="paper-nomap", help=f"one of {', '.join(trinav.PRESETS)}")
    ap.add_argument("--suite", default="paper", help=f"one of {', '.join(trinav.SUITES)}")
    ap.add_argument("--seeds", default="1,2,3,4", help="comma-separated training seeds")
    ap.add_argument("--steps", type=int, default=trinav.PAPER_STEPS, help="env steps per trial")
    ap.add_argument("--grid", action="append", default=[], metavar="FIELD=V1,V2",
                    help="ablation values of a NavEnvConfig field (reward.c1) or a PpoConfig field (ppo.ent_coef); repeatable")
    ap.add_argument("--eval-freq", type=int, default=None, help="evaluate every N env steps (default 10,000; 0 = never)")
    ap.add_argument("--eval-episodes", type=int, default=None)
    ap.add_argument("--checkpoint-every", type=int, default=1, help="updates between checkpoints handed to Tune")
    ap.add_argument("--name", default="trinav-sweep")
    ap.add_argument("--storage", default="~/ray_results", help="experiment storage (shared on a cluster)")
    ap.add_argument("--address", default="local", help="local, auto, HOST:PORT of a head node, or ray://HOST:10001")
    ap.add_argument("--num-cpus", type=int, default=None, help="CPUs of a local instance (default: all)")
    ap.add_argument("--cpus-per-trial", type=float, default=1.0)
    ap.add_argument("--max-concurrent", type=int, default=0, help="0 = as many as the CPUs allow")
    ap.add_argument("--max-failures", type=int, default=2, help="restarts of a failed trial from its checkpoint")
    ap.add_argument("--resume", action="store_true", help="continue the experiment NAME in STORAGE")
    args = ap.parse_args(argv)

    try:
        space = param_space(args.preset, [int(s) for s in args.seeds.split(",") if s], args.steps,
                            _grid_arg(args.grid), args.suite, args.eval_freq, args.eval_episodes,
                            args.checkpoint_every)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    results = run(space, args.name, args.storage, args.address, args.num_cpus, args.cpus_per_trial,
                  args.max_failures, args.max_concurrent, args.resume)
    df = results.get_dataframe()
    cols = [c for c in df.columns if c.startswith("config/") and c not in ("config/preset", "config/suite", "config/steps", "config/checkpoint_every")]
    cols += [c for c in ("time/total_timesteps", "rollout/ep_rew_mean", "eval/success_rate") if c in df.columns]
    print(df[cols].to_string(index=False))
    errors = [r for r in results if r.error is not None]
    for r in errors:
        print(f"trial failed: {r.error}", file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
