"""trinav from Python: the navigation environment (Gymnasium, SB3), planners, scenarios,
evaluation on the paper's suite, traces, and the Rust PPO trainer.

>>> import trinav
>>> env = trinav.NavEnv(preset="paper-nomap", seed=1)          # gymnasium.Env
>>> venv = trinav.VecNavEnv(64, preset="paper-nomap", seed=1)   # gymnasium VectorEnv
>>> rows = trinav.evaluate(["mpc", "dwa"], sizes=[5], levels=["high"], layouts=4)

Everything runs in Rust; errors are Python exceptions (``ValueError`` for bad input,
``TypeError`` for wrong types, ``RuntimeError`` for a closed environment) whose message
names the field and the allowed values. See docs/python.md.
"""

from __future__ import annotations

from typing import Any, Callable, Iterable, Mapping, Optional, Union

from . import _native
from ._native import Planner, Scenario
from .env import NavEnv, VecNavEnv

__all__ = [
    "NavEnv",
    "VecNavEnv",
    "SB3VecNavEnv",
    "Planner",
    "Scenario",
    "evaluate",
    "read_trace",
    "train",
    "preset_config",
    "nest",
    "PRESETS",
    "SUITES",
    "METHODS",
    "LEVELS",
    "SIZES",
    "PAPER_STEPS",
    "ENV_ID",
]

__version__ = "0.1.0"

#: Training presets (``trinav train --preset``).
PRESETS: tuple[str, ...] = tuple(_native.PRESETS)
#: Scenario suites the Rust side knows: ``paper`` (fitted to the paper's path lengths and
#: clearances, the default), ``dense`` (obstacles over the whole ring, on which the paper
#: presets train) and the world families (docs/families.md).
SUITES: tuple[str, ...] = tuple(_native.SUITES)
#: Built-in method names (``policy:DIR``, ``NAME+sshape``, ``NAME+fence`` and
#: ``NAME:FILE.toml`` are accepted too).
METHODS: tuple[str, ...] = tuple(_native.METHODS)
LEVELS: tuple[str, ...] = tuple(_native.LEVELS)
SIZES: tuple[int, ...] = tuple(_native.SIZES)
#: The paper's training budget (env steps).
PAPER_STEPS: int = int(_native.PAPER_STEPS)


#: Gymnasium id: ``gymnasium.make("trinav/Nav-v0", preset=...)`` and
#: ``gymnasium.make_vec("trinav/Nav-v0", num_envs=64, vectorization_mode="vector_entry_point")``.
ENV_ID = "trinav/Nav-v0"


def _register() -> None:
    import gymnasium

    if ENV_ID not in gymnasium.registry:
        # No max_episode_steps: the environment truncates at its scenario's step limit (512).
        gymnasium.register(ENV_ID, entry_point="trinav.env:NavEnv", vector_entry_point="trinav.env:VecNavEnv")


_register()


def __getattr__(name: str) -> Any:
    # SB3VecNavEnv imports stable-baselines3 (and so torch) when they are installed; only
    # pay for that when it is used.
    if name == "SB3VecNavEnv":
        from .sb3 import SB3VecNavEnv

        return SB3VecNavEnv
    raise AttributeError(f"module 'trinav' has no attribute {name!r}")


def nest(overrides: Optional[Mapping[str, Any]]) -> Optional[dict]:
    """Dotted keys to nested dicts: ``{"reward.c1": 0.1}`` -> ``{"reward": {"c1": 0.1}}``.

    Nested dicts pass through (merged with dotted keys of the same section).
    """
    if overrides is None:
        return None
    out: dict[str, Any] = {}
    for key, value in overrides.items():
        if not isinstance(key, str) or not key:
            raise TypeError(f"override keys must be non-empty strings, got {key!r}")
        parts = key.split(".")
        node = out
        for p in parts[:-1]:
            nxt = node.setdefault(p, {})
            if not isinstance(nxt, dict):
                raise ValueError(f"override `{key}`: `{p}` is also given a plain value")
            node = nxt
        if isinstance(value, Mapping):
            value = nest(value)
            existing = node.get(parts[-1])
            if isinstance(existing, dict):
                existing.update(value)  # type: ignore[arg-type]
                continue
        node[parts[-1]] = value
    return out


def evaluate(
    methods: Union[str, Iterable[str]],
    sizes: Iterable[int] = (5, 20),
    levels: Union[str, Iterable[str]] = ("high",),
    layouts: int = 10,
    first_layout: int = 0,
    targets: Optional[int] = None,
    suite: str = "paper",
    scenarios: Optional[Iterable[str]] = None,
    repeats: int = 1,
    dynamics: str = "kinematic",
    noise: bool = True,
    out: Optional[str] = None,
    policies_dir: Optional[str] = None,
) -> list[dict[str, Any]]:
    """Flies every method on the same instances and returns one dict per episode.

    The rows have the columns of ``trinav eval``'s ``episodes.csv`` (plus a boolean
    ``success``), so ``pandas.DataFrame(trinav.evaluate(...))`` is the per-episode table.
    Suite instances: ``sizes`` x ``levels`` x ``layouts`` layout seeds from
    ``first_layout`` x ``targets`` targets (default 4). With ``scenarios`` (TOML files),
    each file's targets x ``repeats`` noise seeds instead. With ``out``, the rows are also
    appended to ``out/episodes.csv`` and a repeated call only runs what is missing.
    """
    if isinstance(methods, str):
        methods = [m for m in methods.split(",") if m]
    if isinstance(levels, str):
        levels = [lv for lv in levels.split(",") if lv]
    return _native.evaluate(
        list(methods),
        sizes=[int(s) for s in sizes],
        levels=list(levels),
        layouts=int(layouts),
        first_layout=int(first_layout),
        targets=targets,
        suite=suite,
        scenarios=None if scenarios is None else [str(s) for s in scenarios],
        repeats=int(repeats),
        dynamics=dynamics,
        noise=bool(noise),
        out=None if out is None else str(out),
        policies_dir=None if policies_dir is None else str(policies_dir),
    )


def read_trace(path: str) -> dict[str, Any]:
    """Reads a JSON Lines trace (``trinav simulate --trace``) into NumPy arrays.

    Keys: ``step``, ``t``, ``x``, ``y``, ``z``, ``yaw``, ``u``, ``r_cmd``, ``r``,
    ``energy_j``, ``plan_time_s``, ``clearance_centre``, ``clearance_surface`` (one entry
    per step; NaN where undefined), ``ranges`` (steps x beams, NaN = no return),
    ``dynamic`` (steps x moving obstacles x (x, y, radius)), ``header`` and ``outcome``
    (dicts; ``outcome`` is None for a trace cut short).
    """
    return _native.read_trace(str(path))


def preset_config(
    preset: str,
    suite: str = "paper",
    env_overrides: Optional[Mapping[str, Any]] = None,
    ppo_overrides: Optional[Mapping[str, Any]] = None,
) -> dict[str, Any]:
    """The effective ``{"env": NavEnvConfig, "ppo": PpoConfig}`` of a preset with
    overrides (dotted or nested keys), validated: what ``train`` would use."""
    return _native.preset_config(preset, suite, nest(env_overrides), nest(ppo_overrides))


def train(
    preset: str,
    seed: Optional[int] = None,
    steps: Optional[int] = None,
    out: Optional[str] = None,
    suite: str = "paper",
    env_overrides: Optional[Mapping[str, Any]] = None,
    ppo_overrides: Optional[Mapping[str, Any]] = None,
    resume: Optional[str] = None,
    eval_freq: Optional[int] = None,
    eval_episodes: Optional[int] = None,
    checkpoint_freq: int = 0,
    callback: Optional[Callable[[dict[str, Any]], Optional[bool]]] = None,
) -> dict[str, Any]:
    """Trains a preset with the Rust PPO trainer, as ``trinav train`` does.

    Same preset, seed and steps give the same weights as the command line. Overrides are
    dicts of ``NavEnvConfig`` / ``PpoConfig`` fields, dotted (``{"reward.c1": 0.1}``) or
    nested. ``callback(metrics)`` gets each update's statistics under SB3's names
    (``time/total_timesteps``, ``rollout/ep_rew_mean``, ``train/approx_kl``,
    ``eval/success_rate`` when evaluated, ...) once the update's checkpoint is written;
    returning ``False`` stops training. ``seed`` defaults to 1. ``resume`` continues from a
    checkpoint directory (e.g. ``OUT/checkpoints/last``); the result equals the
    uninterrupted run's. A resumed run keeps its own seed and PPO settings: a different
    ``seed`` or ``ppo_overrides`` is refused (``ValueError``), as ``trinav train`` refuses
    them. Returns ``{"total_timesteps", "best_eval", "updates", "out"}``.
    """
    return _native.train(
        preset,
        seed=None if seed is None else int(seed),
        steps=None if steps is None else int(steps),
        out=None if out is None else str(out),
        suite=suite,
        env_overrides=nest(env_overrides),
        ppo_overrides=nest(ppo_overrides),
        resume=None if resume is None else str(resume),
        eval_freq=eval_freq,
        eval_episodes=eval_episodes,
        checkpoint_freq=int(checkpoint_freq),
        callback=callback,
    )
