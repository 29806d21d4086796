"""Our algorithms on Gymnasium's own environments through the adapter: learning on Pendulum-v1,
what the run directory records, an exception inside the environment, and Safety-Gymnasium."""
import json
import os

import numpy as np
import gymnasium
import pytest

import safesac
from safesac import _core
from test_runs import Interrupting


def test_sac_learns_gymnasiums_pendulum(tmp_path):
    """SAC (the pendulum_fast settings) on Gymnasium's Pendulum-v1: the evaluation return rises from
    the untrained policy's (about -1200) to a swing-up. 10k steps: at 6k the policy of seed 0 is still
    unsettled on an AVX2 machine (evaluations -102, -552, -794 at 4-6k); at 10k seeds 0-2 end at -99, -142,
    -225 there (session 11)."""
    keys = {"experiment": "pendulum_fast", "seed": 0, "train.total_steps": 10000, "train.eval_every": 1000,
            "train.eval_episodes": 5}
    summary = safesac.train(algo="sac", env=gymnasium.make("Pendulum-v1"), overrides=keys, out=tmp_path / "run")
    with open(tmp_path / "run" / "metrics.jsonl") as f:
        returns = [json.loads(line)["eval/return"] for line in f]
    assert len(returns) == 10
    assert returns[0] < -900, returns  # untrained (1000 steps, no swing-up yet)
    assert summary["eval_return"] > -400, returns
    assert summary["eval_return"] > returns[0] + 500, returns


def test_the_run_directory_says_what_environment_it_was(tmp_path, short):
    env = gymnasium.make("Pendulum-v1")
    safesac.train(algo="sac", env=env, overrides=short, out=tmp_path / "run")
    info = json.loads((tmp_path / "run" / "run.json").read_text())
    assert info["env"] == "gymnasium" and info["environment"]["name"] == "gymnasium/Pendulum-v1"
    assert info["environment"]["obs_dim"] == 3 and info["environment"]["episode_steps"] == 200
    assert 'env.id: Pendulum-v1' in (tmp_path / "run" / "config.yaml").read_text()
    recorded = json.loads((tmp_path / "run" / "gymnasium.json").read_text())
    assert recorded["id"] == "Pendulum-v1" and recorded["action_low"] == [-2.0] and recorded["action_high"] == [2.0]
    # The agent acts in the environment's own action space ([-2, 2]), on single observations and batches.
    agent = safesac.load(tmp_path / "run")
    obs, _ = env.reset(seed=0)
    a = agent.act(obs)
    assert a.shape == (1,) and env.action_space.contains(a)
    assert agent.act(np.stack([obs, obs])).shape == (2, 1)
    # Evaluation makes its environments from the recorded id, as the trainer's evaluations did.
    ev = safesac.evaluate(tmp_path / "run", episodes=2)
    assert ev["env"] == "gymnasium/Pendulum-v1" and len(ev["episode_returns"]) == 2
    with open(tmp_path / "run" / "metrics.jsonl") as f:
        last = json.loads(f.readlines()[-1])
    assert ev["return_mean"] == pytest.approx(last["eval/return"], abs=1e-9)  # same seeds, same episodes


class CostlyPendulum(gymnasium.Wrapper):
    """Pendulum-v1 with info["cost"] = 1 while the angular velocity exceeds 4 rad/s, that raises
    RuntimeError once, at the step fail["at"] of an instance (a crash inside a Python environment)."""

    def __init__(self, fail):
        super().__init__(gymnasium.make("Pendulum-v1"))
        self.fail = fail
        self.steps = 0

    def step(self, action):
        self.steps += 1
        if self.steps == self.fail["at"]:
            self.fail["at"] = None
            raise RuntimeError(f"the simulator broke at step {self.steps}")
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated, truncated, dict(info, cost=float(abs(obs[2]) > 4.0))


def test_an_exception_in_the_environment_surfaces_and_the_run_resumes(tmp_path, short):
    run = tmp_path / "run"
    keys = dict(short, **{"train.checkpoint_every": 200})
    fail = {"at": 450}
    make = lambda: CostlyPendulum(fail)  # noqa: E731  (every instance, training's and evaluation's, has the cost)
    with pytest.raises(RuntimeError, match="the simulator broke at step 450"):
        safesac.train(algo="saclag", env=make, overrides=keys, out=run)
    assert not (run / "summary.json").exists()
    with open(run / "metrics.jsonl") as f:
        assert len(f.readlines()) == 1  # the epoch at step 300
    # The checkpoint of step 400 is intact, and the run continues from it.
    summary = safesac.train(resume=run, env=make)
    assert summary["env_steps"] == 600 and summary["train_cost_rate"] > 0  # info["cost"] was read
    with open(run / "metrics.jsonl") as f:
        assert [json.loads(line)["env_steps"] for line in f] == [300, 600]


def test_resume_replays_the_episode_of_the_checkpoint(tmp_path, short):
    """A Python environment's state is not copied into a checkpoint: its episode's seed and actions
    are, and resume replays them. Stopped and resumed, a run on Pendulum-v1 ends with the numbers of
    one that ran through (Pendulum-v1 is deterministic given its seed)."""
    keys = dict(short, **{"train.checkpoint_every": 0})
    through = safesac.train(algo="sac", env=gymnasium.make("Pendulum-v1"), overrides=keys, out=tmp_path / "a")
    with pytest.raises(KeyboardInterrupt):
        safesac.train(algo="sac", env=lambda: Interrupting({"at": 350}), overrides=keys, out=tmp_path / "b")
    resumed = safesac.train(resume=tmp_path / "b", env=gymnasium.make("Pendulum-v1"))
    assert (tmp_path / "a" / "agent.bin").read_bytes() == (tmp_path / "b" / "agent.bin").read_bytes()
    assert resumed["eval_return"] == through["eval_return"]


def test_adapter_seeds_and_rescales(tmp_path):
    """The adapter passes 32-bit seeds and maps [-1, 1] onto the Box: a seeded Pendulum-v1 run
    starts from the episode that reset(seed=python_seed(...)) gives."""
    assert _core.python_seed(2**40 + 5) < 2**32
    seen = []

    class Recording(gymnasium.Wrapper):
        def reset(self, **kw):
            seen.append(("reset", kw.get("seed")))
            return self.env.reset(**kw)

        def step(self, action):
            seen.append(("step", np.asarray(action).copy()))
            return self.env.step(action)

    keys = {"train.total_steps": 5, "train.warmup_steps": 5, "train.update_after": 5, "train.eval_every": 5,
            "train.eval_episodes": 1}
    safesac.train(algo="sac", env=lambda: Recording(gymnasium.make("Pendulum-v1")), overrides=keys,
                  out=tmp_path / "run", progress=False)
    assert seen[0][0] == "reset" and 0 <= seen[0][1] < 2**32
    steps = [a for kind, a in seen if kind == "step"]
    assert all(a.dtype == np.float32 and a.shape == (1,) and -2 <= a[0] <= 2 for a in steps)
    assert max(abs(a[0]) for a in steps) > 1.0  # rescaled from [-1, 1] to [-2, 2]


@pytest.fixture(scope="module")
def safety_gymnasium():
    from safety_gym import import_safety_gymnasium

    return import_safety_gymnasium()


def test_safesac_trains_on_safety_gymnasiums_point_goal1(tmp_path, safety_gymnasium):
    env = safety_gymnasium.make("SafetyPointGoal1-v0")  # its 6-value step: (obs, reward, cost, ...)
    keys = {"train.total_steps": 1500, "train.warmup_steps": 500, "train.update_after": 500,
            "train.eval_every": 750, "train.eval_episodes": 1, "train.checkpoint_every": 750,
            "algo.actor_hidden": [64, 64], "algo.critic_hidden": [64, 64], "algo.batch_size": 64}
    summary = safesac.train(algo="safesac", env=env, overrides=keys, out=tmp_path / "run")
    run = tmp_path / "run"
    for name in ["metrics.csv", "checkpoint.bin", "agent.bin", "summary.json", "gymnasium.json"]:
        assert (run / name).exists(), name
    assert summary["env"] == "gymnasium" and summary["env_steps"] == 1500 and summary["budget"] == 25
    with open(run / "metrics.jsonl") as f:
        rows = [json.loads(line) for line in f]
    assert [r["env_steps"] for r in rows] == [750, 1500]
    assert all(np.isfinite(r["eval/return"]) and r["eval/cost"] >= 0 for r in rows)
    assert json.loads((run / "run.json").read_text())["environment"]["name"] == "gymnasium/SafetyPointGoal1-v0"
    agent = safesac.load(run)
    obs, _ = env.reset(seed=0)
    assert env.action_space.contains(agent.act(obs).astype(env.action_space.dtype))


def test_several_python_environments_in_lockstep(tmp_path, short):
    keys = dict(short, **{"train.num_envs": 3, "train.total_steps": 600})
    summary = safesac.train(algo="sac", env="Pendulum-v1", overrides=keys, out=tmp_path / "run")
    assert summary["env_steps"] == 600 and summary["train_episodes"] == 3  # three 200-step episodes
