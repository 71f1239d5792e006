"""Type stubs of the Rust extension ``trinav._native`` (python/src/*.rs)."""

from os import PathLike
from typing import Any, Callable, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]

PRESETS: list[str]
SUITES: list[str]
METHODS: list[str]
LEVELS: list[str]
SIZES: list[int]
PAPER_STEPS: int

class VecEnvCore:
    """N environments of one preset, stepped together in Rust (use ``trinav.VecNavEnv``)."""

    def __init__(
        self,
        preset: str,
        suite: str = "paper",
        num_envs: int = 1,
        seed: int = 0,
        env_overrides: Optional[Mapping[str, Any]] = None,
        parallel: str = "auto",
    ) -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def obs_dim(self) -> int: ...
    @property
    def act_dim(self) -> int: ...
    @property
    def action_low(self) -> list[float]: ...
    @property
    def action_high(self) -> list[float]: ...
    @property
    def obs_low(self) -> list[float]: ...
    @property
    def obs_high(self) -> list[float]: ...
    @property
    def preset(self) -> str: ...
    @property
    def suite(self) -> str: ...
    @property
    def execution_sshape(self) -> bool: ...
    @property
    def closed(self) -> bool: ...
    def config(self) -> dict[str, Any]: ...
    def reset(self, obs: npt.NDArray[np.float32], seed: Optional[int] = None) -> None: ...
    def step(
        self,
        actions: npt.NDArray[np.float32],
        obs: npt.NDArray[np.float32],
        rewards: npt.NDArray[np.float32],
        terminated: npt.NDArray[np.bool_],
        truncated: npt.NDArray[np.bool_],
        terminal_obs: npt.NDArray[np.float32],
        success: npt.NDArray[np.int8],
        ep_return: npt.NDArray[np.float64],
        ep_len: npt.NDArray[np.int64],
    ) -> None: ...
    def close(self) -> None: ...

class Scenario:
    """A world: workspace, start, targets, obstacles with their motion, vehicle, sensors."""

    @staticmethod
    def load(path: _Path) -> Scenario: ...
    @staticmethod
    def from_toml(text: str) -> Scenario: ...
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> Scenario: ...
    @staticmethod
    def suite_cell(size: int, level_name: str, seed: int = 0, suite: str = "paper") -> Scenario: ...
    @staticmethod
    def training_world(seed: int = 0) -> Scenario: ...
    @property
    def name(self) -> str: ...
    @property
    def num_targets(self) -> int: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_toml(self) -> str: ...
    def save(self, path: _Path) -> None: ...
    def render(
        self, path: _Path, width: int = 800, trajectories: Optional[Mapping[str, Sequence[tuple[float, float]]]] = None
    ) -> None: ...
    def simulate(
        self,
        planner: Union[Planner, str],
        target: int = 0,
        seed: int = 0,
        noise: bool = True,
        dynamics_name: str = "kinematic",
        trace: Optional[_Path] = None,
        timing: bool = True,
    ) -> dict[str, Any]: ...

class Planner:
    """Any planner of the registry (``mpc``, ``ppo-standard``, ``policy:DIR``, ``NAME+fence``, ...)."""

    def __init__(self, method: str, scenario: Optional[Scenario] = None, policies_dir: Optional[_Path] = None) -> None: ...
    @property
    def method(self) -> str: ...
    @property
    def name(self) -> str: ...
    def reset(self) -> None: ...
    def plan(
        self,
        x: float,
        y: float,
        yaw: float,
        ranges: Sequence[Optional[float]],
        target: tuple[float, float],
        t: float = 0.0,
        step: int = 0,
    ) -> float: ...

def evaluate(
    methods: Sequence[str],
    sizes: Sequence[int] = ...,
    levels: Sequence[str] = ...,
    layouts: int = 10,
    first_layout: int = 0,
    targets: Optional[int] = None,
    suite: str = "paper",
    scenarios: Optional[Sequence[_Path]] = None,
    repeats: int = 1,
    dynamics: str = "kinematic",
    noise: bool = True,
    out: Optional[_Path] = None,
    policies_dir: Optional[_Path] = None,
) -> list[dict[str, Any]]: ...
def train(
    preset: str,
    seed: Optional[int] = None,
    steps: Optional[int] = None,
    out: Optional[_Path] = None,
    suite: str = "paper",
    env_overrides: Optional[Mapping[str, Any]] = None,
    ppo_overrides: Optional[Mapping[str, Any]] = None,
    resume: Optional[_Path] = None,
    eval_freq: Optional[int] = None,
    eval_episodes: Optional[int] = None,
    checkpoint_freq: int = 0,
    callback: Optional[Callable[[dict[str, Any]], Optional[bool]]] = None,
) -> dict[str, Any]: ...
def preset_config(
    preset: str,
    suite: str = "paper",
    env_overrides: Optional[Mapping[str, Any]] = None,
    ppo_overrides: Optional[Mapping[str, Any]] = None,
) -> dict[str, Any]: ...
def export_policy(
    dir: _Path,
    preset: str,
    params: Sequence[float],
    obs_mean: Sequence[float],
    obs_var: Sequence[float],
    suite: str = "paper",
    env_overrides: Optional[Mapping[str, Any]] = None,
    ppo_overrides: Optional[Mapping[str, Any]] = None,
) -> None: ...
def read_trace(path: _Path) -> dict[str, Any]: ...
def policy_act(dir: _Path, obs: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]: ...
