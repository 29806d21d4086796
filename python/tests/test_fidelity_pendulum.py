"""Our pendulum against Gymnasium's Pendulum-v1 (docs/fidelity.md): from the same state, the same
torques give the same observations, rewards and time limit."""
import gymnasium
import numpy as np
import pytest

import safesac

EPISODES, STEPS, TOL = 100, 200, 1e-5


def test_pendulum_matches_gymnasiums_pendulum_v1():
    ref = gymnasium.make("Pendulum-v1")  # with its TimeLimit (200 steps)
    ours = safesac.make("pendulum")
    np.testing.assert_array_equal(ours.observation_space.low, ref.observation_space.low)
    np.testing.assert_array_equal(ours.observation_space.high, ref.observation_space.high)
    rng = np.random.default_rng(16)
    worst = {"obs": 0.0, "reward": 0.0}
    for k in range(EPISODES):
        # Their reset's range, and beyond it in speed so that the speed clip is exercised too.
        state = [rng.uniform(-np.pi, np.pi), rng.uniform(-1, 1) if k % 2 else rng.uniform(-8, 8)]
        ref.reset(seed=k)
        ref.unwrapped.state = np.array(state)
        obs, _ = ours.reset(seed=k, options={"state": state})
        np.testing.assert_allclose(obs, ref.unwrapped._get_obs(), rtol=0, atol=TOL)
        torques = rng.uniform(-2, 2, (STEPS, 1)).astype(np.float32)
        for t, u in enumerate(torques):
            o_ref, r_ref, te_ref, tr_ref, _ = ref.step(u)
            o, r, te, tr, _ = ours.step(u / 2)  # our action 1 is their 2 N m
            worst["obs"] = max(worst["obs"], float(np.max(np.abs(o - o_ref))))
            worst["reward"] = max(worst["reward"], abs(r - r_ref))
            assert (te, tr) == (te_ref, tr_ref), (k, t)
        assert tr, "both end at the time limit"
    assert worst["obs"] <= TOL and worst["reward"] <= TOL, worst


def test_the_state_hook_is_checked():
    env = safesac.make("pendulum")
    env.reset(seed=0)
    obs, _ = env.reset(seed=0, options={"state": [np.pi / 2, 3.0]})
    np.testing.assert_allclose(obs, [0.0, 1.0, 3.0], atol=1e-7)
    for bad, match in [({"state": [1.0]}, "theta, theta_dot"), ({"angle": 1.0}, "unknown key 'angle'"),
                       ({"state": [float("nan"), 0.0]}, "not a finite number")]:
        with pytest.raises(ValueError, match=match):
            env.reset(seed=0, options=bad)
