"""trinav.NavEnv as a gymnasium.Env: the checker, spaces, seeding, episode ends, bad input."""

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import trinav
from conftest import is_first_obs


@pytest.mark.parametrize("preset", ["paper-nomap", "paper-standard", "trinav-avoid"])
def test_check_env_passes(preset):
    env = trinav.NavEnv(preset=preset, seed=3)
    check_env(env, skip_render_check=True)


def test_spaces_are_the_papers():
    nomap = trinav.NavEnv("paper-nomap")
    assert nomap.observation_space.shape == (10,) and nomap.observation_space.dtype == np.float32
    assert (nomap.observation_space.low == 0).all() and (nomap.observation_space.high == 1).all()
    std = trinav.NavEnv("paper-standard")
    assert std.observation_space.shape == (68,)
    assert (std.observation_space.low[:64] == -1).all() and (std.observation_space.low[64:] == 0).all()
    for env in (nomap, std):
        assert env.action_space.shape == (1,)
        assert env.action_space.low[0] == -1.0 and env.action_space.high[0] == 1.0


def rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(rewards)


def test_same_seed_same_episode_other_seed_other_episode():
    env = trinav.NavEnv("paper-nomap")
    acts = np.random.default_rng(0).uniform(-1, 1, (60, 1)).astype(np.float32)
    o1, r1 = rollout(env, 7, acts)
    o2, r2 = rollout(env, 7, acts)
    o3, _ = rollout(env, 8, acts)
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(r1, r2)
    assert not np.array_equal(o1[0], o3[0])
    assert is_first_obs(o1[0]) and not is_first_obs(o1[5])


def test_constructor_seed_drives_the_first_reset():
    a, _ = trinav.NavEnv("paper-nomap", seed=11).reset()
    b, _ = trinav.NavEnv("paper-nomap", seed=11).reset()
    c, _ = trinav.NavEnv("paper-nomap").reset(seed=11)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)


def test_episode_ends_then_step_needs_reset():
    env = trinav.NavEnv("paper-nomap", seed=2)
    env.reset()
    for _ in range(600):
        obs, r, term, trunc, info = env.step(np.array([1.0], dtype=np.float32))
        if term or trunc:
            break
    assert term or trunc, "a full-rate turn ends within the 512-step limit"
    if trunc and not term:
        assert "is_success" in info and info["is_success"] is False
    assert env.observation_space.contains(obs)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.array([0.0], dtype=np.float32))
    env.reset()
    env.step(np.array([0.0], dtype=np.float32))


def test_actions_are_clipped_to_the_bounds():
    env = trinav.NavEnv("paper-nomap")
    acts_big = np.full((30, 1), 5.0, dtype=np.float32)
    acts_one = np.full((30, 1), 1.0, dtype=np.float32)
    o_big, _ = rollout(env, 4, acts_big)
    o_one, _ = rollout(env, 4, acts_one)
    np.testing.assert_array_equal(o_big, o_one)


def test_float64_and_scalar_actions_are_accepted():
    env = trinav.NavEnv("paper-nomap", seed=1)
    env.reset()
    env.step(np.array([0.25]))
    env.step(0.25)
    env.step([0.25])


@pytest.mark.parametrize(
    "action, exc, words",
    [
        (np.array([np.nan], dtype=np.float32), ValueError, "finite"),
        (np.array([np.inf]), ValueError, "finite"),
        (np.zeros(2, dtype=np.float32), ValueError, "shape (1,)"),
        (np.zeros((1, 3), dtype=np.float32), ValueError, "shape (1,)"),
        (np.array(["a"]), TypeError, "dtype"),
        (np.array([True]), TypeError, "dtype"),
    ],
)
def test_bad_actions_raise_clear_errors(action, exc, words):
    env = trinav.NavEnv("paper-nomap", seed=1)
    env.reset()
    with pytest.raises(exc) as e:
        env.step(action)
    assert words in str(e.value)
    # The env is still usable after a refused action.
    env.step(np.array([0.0], dtype=np.float32))


def test_closed_env_refuses_to_step():
    env = trinav.NavEnv("paper-nomap", seed=1)
    env.reset()
    env.close()
    with pytest.raises(RuntimeError, match="closed"):
        env.step(np.array([0.0], dtype=np.float32))
    with pytest.raises(RuntimeError, match="closed"):
        env.reset()


def test_unknown_names_and_overrides_are_refused_by_name():
    with pytest.raises(ValueError, match="unknown preset `nope`.*paper-nomap"):
        trinav.NavEnv("nope")
    with pytest.raises(ValueError, match="unknown suite `dense-ish`.*paper"):
        trinav.NavEnv("paper-nomap", suite="dense-ish")
    with pytest.raises(ValueError, match="reward.c9"):
        trinav.NavEnv("paper-nomap", env_overrides={"reward": {"c9": 1.0}})
    with pytest.raises(ValueError, match="r_bar"):
        trinav.NavEnv("paper-nomap", env_overrides={"reward": {"r_bar": -5.0}})
    with pytest.raises(TypeError, match="env_overrides.reward"):
        trinav.NavEnv("paper-nomap", env_overrides={"reward": object()})


def test_env_overrides_change_the_environment():
    # The dense suite: its obstacles are close enough to the start for a full-rate turn to hit.
    base = trinav.NavEnv("paper-nomap", suite="dense")
    bigger = trinav.NavEnv("paper-nomap", suite="dense", env_overrides={"reward": {"r_bar": 500.0}})
    def terminal_reward(env):
        env.reset(seed=5)
        while True:
            _, r, term, trunc, _ = env.step(np.array([1.0], dtype=np.float32))
            if term or trunc:
                return r, term
    (r1, t1), (r2, t2) = terminal_reward(base), terminal_reward(bigger)
    # A full-rate turn from this seed ends in a collision or exit, where -R_bar replaces
    # the shaping reward.
    assert t1 and t2
    assert r2 == pytest.approx(10 * r1) and r1 == pytest.approx(-50.0)


def test_gymnasium_make_and_make_vec_build_the_environments():
    import gymnasium

    env = gymnasium.make(trinav.ENV_ID, preset="paper-standard", seed=2)
    obs, _ = env.reset()
    assert obs.shape == (68,)
    env.step(env.action_space.sample())
    venv = gymnasium.make_vec(trinav.ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", preset="paper-nomap")
    obs, _ = venv.reset(seed=1)
    assert obs.shape == (3, 10)
