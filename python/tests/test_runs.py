"""Runs from Python: the CLI's run directory, train / load / act, evaluate and export as the CLI's,
observations equal to the CLI's, Ctrl-C, and bad arguments."""
import csv
import json
import os
import signal

import numpy as np
import gymnasium
import pytest

import safesac
from safesac import _core
from conftest import kv

TIMING_COLUMNS = {"wall_seconds", "train/fps", "crc32c"}  # a row's checksum covers its wall time


def metrics_without_timing(run_dir):
    with open(os.path.join(run_dir, "metrics.csv")) as f:
        rows = list(csv.DictReader(f))
    return [{k: v for k, v in row.items() if k not in TIMING_COLUMNS} for row in rows]


def test_train_writes_the_cli_run_directory(tmp_path, short, cli):
    keys = dict(short, seed=3)
    summary = safesac.train(algo="safesac", env="pendulum_safe", overrides=keys, out=tmp_path / "py")
    # safesac.train shows a progress bar of its own instead of the C++ progress line.
    cli("train", "algo=safesac", "env=pendulum_safe", "train.progress=off", *kv(keys), "--out", tmp_path / "cli")
    py, cl = tmp_path / "py", tmp_path / "cli"
    for name in ["config.yaml", "run.json", "metrics.csv", "metrics.jsonl", "summary.json", "agent.bin",
                 "checkpoint.bin"]:
        assert (py / name).exists(), name
    assert (py / "config.yaml").read_text() == (cl / "config.yaml").read_text()
    assert (py / "run.json").read_text() == (cl / "run.json").read_text()
    assert (py / "agent.bin").read_bytes() == (cl / "agent.bin").read_bytes()  # same seed, same numbers
    assert metrics_without_timing(py) == metrics_without_timing(cl)
    on_disk = json.loads((py / "summary.json").read_text())
    del on_disk["crc32c"]  # the file's checksum (README: every file of a run carries one)
    assert summary["dir"] == str(py)
    assert {k: v for k, v in summary.items() if k != "dir"} == on_disk
    assert summary["env_steps"] == 600 and summary["algo"] == "safesac" and summary["seed"] == 3


def test_load_and_act_on_single_observations_and_batches(tmp_path, short):
    safesac.train(algo="sac", env="point_goal1", overrides=short, out=tmp_path / "run")
    agent = safesac.load(tmp_path / "run")
    assert agent.source.endswith("agent.bin")
    env = safesac.make("point_goal1")
    obs = np.stack([env.reset(seed=s)[0] for s in range(5)])
    batch = agent.act(obs)
    assert batch.shape == (5, 2) and batch.dtype == np.float32
    assert np.all(np.abs(batch) <= 1) and batch.std() > 0
    for k in range(5):
        np.testing.assert_allclose(agent.act(obs[k]), batch[k], rtol=1e-6, atol=1e-7)
    np.testing.assert_array_equal(agent.act(obs), batch)  # the mean action: same every time
    sampled = agent.act(obs, deterministic=False)
    assert sampled.shape == batch.shape and not np.array_equal(sampled, batch)
    assert agent.act(obs[:0]).shape == (0, 2)
    with pytest.raises(ValueError, match="obs"):
        agent.act(np.zeros(7, np.float32))


def test_evaluate_and_export_are_the_clis(tmp_path, short, cli):
    run = tmp_path / "run"
    safesac.train(algo="saclag", env="pendulum_safe", overrides=short, out=run)
    ours = safesac.evaluate(run, episodes=3, out=tmp_path / "py_eval.json")
    cli("eval", run, "--episodes", 3, "--out", tmp_path / "cli_eval.json")
    theirs = json.loads((tmp_path / "cli_eval.json").read_text())
    assert ours.pop("out") == str(tmp_path / "py_eval.json")
    assert ours == theirs == json.loads((tmp_path / "py_eval.json").read_text())
    sampled = safesac.evaluate(run, episodes=3, sampled=True)
    cli("eval", run, "--episodes", 3, "--sampled", "--out", tmp_path / "cli_sampled.json")
    assert sampled.pop("out") == str(run / "eval_sampled.json")
    assert sampled == json.loads((tmp_path / "cli_sampled.json").read_text())
    assert sampled["actions"] == "sampled" and sampled["mean_action"] != ours["mean_action"]
    with pytest.raises(ValueError, match="--video-episode: 5 is not one of the 3 episodes"):
        safesac.evaluate(run, episodes=3, video=tmp_path / "v.mp4", video_episode=5)
    msg = safesac.export(run, tmp_path / "py.hpp")
    cli("export", run, "--out", tmp_path / "cli.hpp")
    assert "exported saclag on pendulum_safe" in msg
    assert (tmp_path / "py.hpp").read_text() == (tmp_path / "cli.hpp").read_text()


def test_observations_equal_the_clis_for_the_same_seed(tmp_path, short, cli):
    """`safesac eval` steps C++ environments from the run's evaluation seeds; the same episodes
    through safesac.make (same seeds, the loaded agent's actions on the same batch) give the same
    returns and costs, to the last bit."""
    run = tmp_path / "run"
    episodes = 3
    safesac.train(algo="sac", env="point_goal1", overrides=dict(short, seed=5), out=run)
    cli("eval", run, "--episodes", episodes, "--out", tmp_path / "eval.json")
    theirs = json.loads((tmp_path / "eval.json").read_text())
    agent = safesac.load(run, checkpoint=run / "checkpoint.bin")  # eval prefers the latest checkpoint
    envs = [safesac.make("point_goal1") for _ in range(episodes)]
    base = _core.evaluation_seed(5)
    obs = np.stack([env.reset(seed=_core.derive_seed(base, k))[0] for k, env in enumerate(envs)])
    returns, costs, done = np.zeros(episodes), np.zeros(episodes), np.zeros(episodes, bool)
    while not done.all():
        actions = agent.act(obs)
        for k, env in enumerate(envs):
            if done[k]:
                continue
            obs[k], r, terminated, truncated, info = env.step(actions[k])
            returns[k] += r
            costs[k] += info["cost"]
            done[k] = terminated or truncated
    assert returns.tolist() == theirs["episode_returns"]
    assert costs.tolist() == theirs["episode_costs"]


def test_resume_from_python_continues_a_stopped_run(tmp_path, short):
    run = tmp_path / "run"
    safesac.train(algo="sac", env="pendulum", overrides=dict(short, **{"train.total_steps": 300}), out=run)
    summary = safesac.train(resume=run, overrides={"train.total_steps": 600})
    assert summary["env_steps"] == 600
    with pytest.raises(ValueError, match="algo.batch_size"):
        safesac.train(resume=run, overrides={"algo.batch_size": 8})


class Interrupting(gymnasium.Wrapper):
    """Pendulum-v1 that sends this process SIGINT (as Ctrl-C does) once, at the step signal_at["at"]
    of an instance."""

    def __init__(self, signal_at):
        super().__init__(gymnasium.make("Pendulum-v1"))
        self.signal_at = signal_at
        self.steps = 0

    def step(self, action):
        self.steps += 1
        if self.steps == self.signal_at["at"]:
            self.signal_at["at"] = None
            os.kill(os.getpid(), signal.SIGINT)
        return self.env.step(action)


def test_ctrl_c_writes_a_checkpoint_and_raises_keyboard_interrupt(tmp_path, short):
    run = tmp_path / "run"
    keys = dict(short, **{"train.checkpoint_every": 0})  # checkpoints only at the end or on a stop
    previous = signal.getsignal(signal.SIGINT)
    at = {"at": 250}
    with pytest.raises(KeyboardInterrupt, match="checkpoint written"):
        safesac.train(algo="sac", env=lambda: Interrupting(at), overrides=keys, out=run)
    assert signal.getsignal(signal.SIGINT) is previous  # Python's handler is back
    assert (run / "checkpoint.bin").exists() and not (run / "summary.json").exists()
    summary = safesac.train(resume=run, env=lambda: Interrupting(at))
    assert summary["env_steps"] == 600


def test_a_wrapper_that_cannot_be_recreated_asks_for_a_function(tmp_path, short):
    with pytest.raises(ValueError, match="pass env=<a function"):
        safesac.train(algo="sac", env=Interrupting({"at": None}), overrides=short, out=tmp_path / "run")
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("overrides, key", [
    ({"algo.batch_size": -1}, "algo.batch_size"),
    ({"train.no_such_key": 1}, "train.no_such_key"),
    ({"algo.actor_lr": "fast"}, "algo.actor_lr"),
    (["seed"], "seed"),
])
def test_bad_train_arguments_raise_value_error_naming_the_key(tmp_path, overrides, key):
    with pytest.raises(ValueError, match=key.replace(".", r"\.")):
        safesac.train(algo="sac", env="pendulum", overrides=overrides, out=tmp_path / "run")
    assert not (tmp_path / "run").exists()  # refused before anything was written


def test_bad_algo_env_and_run_dir(tmp_path):
    with pytest.raises(ValueError, match="algo"):
        safesac.train(algo="ppo2", env="pendulum", out=tmp_path / "a")
    with pytest.raises(ValueError, match="Box"):
        safesac.train(algo="sac", env=gymnasium.make("CartPole-v1"), out=tmp_path / "b")
    with pytest.raises(RuntimeError, match="holds no run"):
        safesac.load(tmp_path)


def test_the_gil_is_free_while_cpp_trains(tmp_path, short):
    """Training runs in C++ without the GIL: the main thread goes on running Python meanwhile, never
    held up for long (holding the GIL through the C++ loop would stop it for the whole run)."""
    import threading
    import time

    done = threading.Event()
    keys = dict(short, **{"train.total_steps": 3000, "train.eval_every": 3000})

    def run():
        try:
            safesac.train(algo="sac", env="pendulum", overrides=keys, out=tmp_path / "run", progress=False)
        finally:
            done.set()

    worker = threading.Thread(target=run)
    start = last = time.perf_counter()
    longest = 0.0
    worker.start()
    while not done.is_set():
        now = time.perf_counter()
        longest, last = max(longest, now - last), now
    worker.join()
    elapsed = time.perf_counter() - start
    assert (tmp_path / "run" / "summary.json").exists()
    assert longest < 0.25 * elapsed, (longest, elapsed)
