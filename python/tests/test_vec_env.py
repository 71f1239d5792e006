"""trinav.VecNavEnv as a Gymnasium VectorEnv (same-step autoreset) and trinav.SB3VecNavEnv
with SB3's VecEnv semantics (reset on done, terminal_observation, TimeLimit.truncated),
checked directly so they need neither torch nor stable-baselines3."""

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import trinav
from conftest import is_first_obs
from trinav.sb3 import SB3VecNavEnv

N = 16


def test_gymnasium_vector_env_declares_same_step_autoreset_and_batches_spaces():
    v = trinav.VecNavEnv(N, preset="paper-nomap", seed=1)
    assert v.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert v.observation_space.shape == (N, 10) and v.action_space.shape == (N, 1)
    obs, info = v.reset()
    assert obs.shape == (N, 10) and obs.dtype == np.float32 and info == {}
    assert all(is_first_obs(o) for o in obs)
    assert v.single_observation_space.contains(obs[0])


def run_vector(v, steps, action):
    """Steps with a constant action; checks the autoreset contract on the way and returns
    every finished episode as (env, return, length, terminated, truncated)."""
    obs, _ = v.reset(seed=3)
    ret = np.zeros(v.num_envs)
    length = np.zeros(v.num_envs, dtype=int)
    finished = []
    a = np.full((v.num_envs, 1), action, dtype=np.float32)
    for _ in range(steps):
        obs, r, term, trunc, info = v.step(a)
        ret += r
        length += 1
        done = term | trunc
        if done.any():
            np.testing.assert_array_equal(info["_final_obs"], done)
            np.testing.assert_array_equal(info["_episode"], done)
            for i in np.flatnonzero(done):
                # Same step: the returned observation starts the next episode, the
                # terminal one is in final_obs.
                assert is_first_obs(obs[i]) and not is_first_obs(info["final_obs"][i])
                assert info["episode"]["l"][i] == length[i]
                assert info["episode"]["r"][i] == pytest.approx(ret[i], rel=1e-5, abs=1e-4)
                finished.append((i, ret[i], length[i], bool(term[i]), bool(trunc[i])))
                ret[i], length[i] = 0.0, 0
        else:
            assert "final_obs" not in info
        for i in np.flatnonzero(~done):
            assert not is_first_obs(obs[i])
    return finished


def test_vector_autoreset_keeps_terminal_observations_and_episode_statistics():
    # The dense suite's worlds put obstacles close enough to the start that some full-rate
    # turns end in a collision and others circle to the step limit: both ends are seen.
    v = trinav.VecNavEnv(N, preset="paper-nomap", suite="dense", seed=3)
    finished = run_vector(v, 600, 1.0)
    assert any(t for *_, t, _ in finished), "some full-rate turns hit an obstacle or leave"
    assert any(tr for *_, tr in finished), "some full-rate turns circle until the step limit"
    for _, _, length, term, trunc in finished:
        assert term != trunc
        if trunc:
            assert length == 512


def test_same_seed_same_batches_and_reset_seed_restarts():
    acts = np.random.default_rng(1).uniform(-1, 1, (80, N, 1)).astype(np.float32)
    def run(v, seed):
        o, _ = v.reset(seed=seed)
        out = [o]
        for a in acts:
            o, r, te, tr, _ = v.step(a)
            out += [o, r[:, None], te[:, None], tr[:, None]]
        return out
    a = run(trinav.VecNavEnv(N, seed=0), 5)
    v = trinav.VecNavEnv(N, seed=0)
    run(v, 9)
    b = run(v, 5)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


def test_results_do_not_depend_on_threads():
    acts = np.random.default_rng(2).uniform(-1, 1, (40, 4, 1)).astype(np.float32)
    outs = []
    for parallel in ("never", "always"):
        v = trinav.VecNavEnv(4, preset="paper-standard", seed=4, parallel=parallel)
        o, _ = v.reset()
        seq = [o]
        for a in acts:
            o, r, *_ = v.step(a)
            seq += [o, r]
        outs.append(np.concatenate([x.ravel() for x in seq]))
    np.testing.assert_array_equal(outs[0], outs[1])


def test_copy_false_returns_alternating_buffers_written_in_place():
    v = trinav.VecNavEnv(4, seed=1, copy=False)
    v.reset()
    a = np.zeros((4, 1), dtype=np.float32)
    o1, *_ = v.step(a)
    keep = o1.copy()
    o2, *_ = v.step(a)
    assert o1 is not o2
    np.testing.assert_array_equal(o1, keep)  # still valid one step later
    o3, *_ = v.step(a)
    assert o3 is o1  # two buffer sets alternate


def test_vector_bad_input():
    v = trinav.VecNavEnv(4, seed=1)
    v.reset()
    with pytest.raises(ValueError, match=r"shape \(4, 1\)"):
        v.step(np.zeros((3, 1), dtype=np.float32))
    with pytest.raises(TypeError, match="dtype"):
        v.step(np.array(["x"] * 4))
    bad = np.zeros((4, 1), dtype=np.float32)
    bad[2, 0] = np.nan
    with pytest.raises(ValueError, match="env 2"):
        v.step(bad)
    with pytest.raises(TypeError, match="one int seed"):
        v.reset(seed=[1, 2, 3, 4])
    with pytest.raises(ValueError, match="num_envs"):
        trinav.VecNavEnv(0)
    with pytest.raises(ValueError, match="parallel"):
        trinav.VecNavEnv(2, parallel="sometimes")
    v.close()
    with pytest.raises(RuntimeError, match="closed"):
        v.step(np.zeros((4, 1), dtype=np.float32))


def test_native_core_refuses_wrong_buffers_without_crashing():
    core = trinav._native.VecEnvCore("paper-nomap", "paper", 2, 0, None, "never")
    obs = np.zeros((2, 10), dtype=np.float32)
    core.reset(obs, None)
    with pytest.raises(ValueError, match="obs must have shape"):
        core.reset(np.zeros((2, 9), dtype=np.float32), None)
    with pytest.raises(TypeError):
        core.reset(np.zeros((2, 10), dtype=np.float64), None)
    with pytest.raises(ValueError, match="C-contiguous"):
        core.reset(np.zeros((10, 2), dtype=np.float32).T, None)
    acts = np.zeros((2, 1), dtype=np.float32)
    bufs = [np.zeros(2, dtype=t) for t in (np.float32, np.bool_, np.bool_)]
    rest = (np.zeros(2, np.int8), np.zeros(2), np.zeros(2, np.int64))
    fortran_obs = np.zeros((10, 2), dtype=np.float32).T  # rows would not be environments
    with pytest.raises(ValueError, match="C-contiguous"):
        core.step(acts, fortran_obs, *bufs, np.zeros((2, 10), dtype=np.float32), *rest)
    with pytest.raises(ValueError, match="rewards must have length"):
        core.step(acts, obs, np.zeros(3, np.float32), *bufs[1:], np.zeros((2, 10), dtype=np.float32), *rest)
    core.step(acts, obs, *bufs, np.zeros((2, 10), dtype=np.float32), *rest)


# --- SB3 VecEnv protocol -------------------------------------------------------------


def test_sb3_protocol_reset_on_done_and_terminal_observation():
    v = SB3VecNavEnv(N, preset="paper-nomap", suite="dense", seed=3)
    assert v.num_envs == N and v.observation_space.shape == (10,) and v.action_space.shape == (1,)
    obs = v.reset()
    assert obs.shape == (N, 10)
    ret = np.zeros(N)
    length = np.zeros(N, dtype=int)
    seen_trunc = seen_term = False
    a = np.ones((N, 1), dtype=np.float32)
    for _ in range(600):
        v.step_async(a)
        obs, rewards, dones, infos = v.step_wait()
        assert rewards.shape == (N,) and dones.dtype == np.bool_ and len(infos) == N
        ret += rewards
        length += 1
        for i in range(N):
            if dones[i]:
                info = infos[i]
                term_obs = info["terminal_observation"]
                assert term_obs.shape == (10,) and not is_first_obs(term_obs)
                assert is_first_obs(obs[i]), "SB3 semantics: the env was reset in this step"
                assert info["episode"]["l"] == length[i]
                assert info["episode"]["r"] == pytest.approx(ret[i], rel=1e-5, abs=1e-4)
                if info["TimeLimit.truncated"]:
                    seen_trunc = True
                    assert length[i] == 512 and info["is_success"] is False
                else:
                    seen_term = True
                    assert length[i] < 512
                ret[i], length[i] = 0.0, 0
            else:
                assert infos[i] == {}
    assert seen_trunc and seen_term


def test_sb3_seed_then_reset_is_reproducible_and_helpers_answer_per_env():
    v = SB3VecNavEnv(4, seed=0)
    assert v.seed(21) == [21] * 4
    a = v.reset()
    v.step(np.zeros((4, 1), dtype=np.float32))
    v.seed(21)
    b = v.reset()
    np.testing.assert_array_equal(a, b)
    assert v.env_is_wrapped(object) == [False] * 4
    assert v.get_attr("render_mode") == [None] * 4
    assert len(v.get_attr("num_envs", indices=[0, 2])) == 2
    with pytest.raises(RuntimeError, match="step_async"):
        v.step_wait()
    with pytest.raises(ValueError, match="env 0"):
        v.step(np.full((4, 1), np.nan, dtype=np.float32))
    v.close()


def test_sb3_takes_the_gymnasium_envs_arguments_and_names_a_wrong_one():
    v = SB3VecNavEnv(2, preset="paper-standard", suite="dense", seed=2, parallel="never")
    assert v.num_envs == 2 and v.observation_space.shape == (68,)
    v.close()
    with pytest.raises(TypeError, match="sed"):
        SB3VecNavEnv(2, sed=1)
    with pytest.raises(TypeError, match="copy"):
        SB3VecNavEnv(2, copy=False)
    with pytest.raises(ValueError, match="parallel"):
        SB3VecNavEnv(2, parallel="sometimes")


def test_sb3_and_gymnasium_views_see_the_same_environments():
    acts = np.random.default_rng(3).uniform(-1, 1, (50, 4, 1)).astype(np.float32)
    g = trinav.VecNavEnv(4, seed=8)
    s = SB3VecNavEnv(4, seed=8)
    og, _ = g.reset()
    os_ = s.reset()
    np.testing.assert_array_equal(og, os_)
    for a in acts:
        og, rg, te, tr, _ = g.step(a)
        os_, rs, dones, _ = s.step(a)
        np.testing.assert_array_equal(og, os_)
        np.testing.assert_array_equal(rg, rs)
        np.testing.assert_array_equal(te | tr, dones)
