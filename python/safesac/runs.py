"""Training, loading, evaluating and exporting runs: the command line's code paths, from Python.

A run directory written here is the one `safesac train` writes (config.yaml, run.json, metrics,
checkpoints, agent.bin, summary.json); a run on a Python environment also holds gymnasium.json.
"""
import math
import sys

import numpy as np
import gymnasium

from . import _core
from . import adapter
from ._values import overrides as _overrides
from .envs import world_name
from .registration import WORLDS, world_of


def _is_world(env):
    return isinstance(env, str) and (env in WORLDS or world_of(env) is not None)


class _Progress:
    """A tqdm bar (a widget in a notebook) fed from the trainer's stop hook."""

    def __init__(self):
        self.bar = None

    def __call__(self, steps, total, last_return, last_cost, eval_return):
        if self.bar is None:
            from tqdm.auto import tqdm

            self.bar = tqdm(total=total, unit="step", dynamic_ncols=True)
        self.bar.update(steps - self.bar.n)
        if not math.isnan(last_return):
            self.bar.set_postfix(ret=f"{last_return:.1f}", cost=f"{last_cost:.1f}", eval=f"{eval_return:.1f}",
                                 refresh=False)
        return False

    def close(self):
        if self.bar is not None:
            self.bar.close()


def train(algo=None, env=None, overrides=None, out=None, *, config=None, overwrite=False, resume=None,
          progress=True):
    """Trains `algo` on `env` into the run directory `out` (default runs/<date>-<time>-<algo>-<env>-s<seed>)
    and returns its summary.json as a dict (plus "dir").

    env: one of our worlds ("point_goal1" or "safesac/PointGoal1-v0"), a Gymnasium id, a
    gymnasium.Env with Box spaces, or a function returning a new one. overrides: {key: value} or
    ["key=value"], as on the command line (algo.*, env.*, train.*, seed, experiment). resume: a run
    directory to continue from its latest checkpoint (pass the same env for a run on a Python
    environment). Ctrl-C writes a checkpoint and raises KeyboardInterrupt; an exception raised by a
    Python environment propagates as itself, leaving the last checkpoint (resume=DIR continues).
    """
    keys = _overrides(overrides)
    if resume is not None and (algo is not None or config is not None or out is not None or overwrite):
        raise ValueError("resume: continues a run with its own config.yaml; algo, config, out and overwrite do not apply")
    source = None
    if resume is not None:
        run_env = adapter.recorded(str(resume))
        if run_env is not None:
            if env is None:
                env = run_env["id"]
            source = adapter.EnvSource(env)
            if adapter.describe(source.first) != run_env["id"]:
                raise ValueError(f"env: {resume} was trained on {run_env['id']!r}, not {adapter.describe(source.first)!r}")
        elif env is not None:
            raise ValueError(f"env: {resume} is a run on one of our worlds; it needs no env")
    else:
        if algo is not None:
            keys = [f"algo={algo}"] + keys
        if env is not None and _is_world(env):
            keys = [f"env={world_name(env)}"] + keys
        elif env is not None:
            source = adapter.EnvSource(env)
            given = {kv.split("=", 1)[0] for kv in keys}
            keys = [f"{k}={v}" for k, v in adapter.env_keys(source.first).items() if k not in given] + keys
    if progress:
        keys.append("train.progress=off")  # the bar below instead of the C++ progress line
    bar = _Progress() if progress else None
    # A run on a Python environment records it (gymnasium.json) as soon as its directory exists.
    started = (lambda run_dir: adapter.record(run_dir, source.first)) if source is not None and resume is None else None
    try:
        run_dir = resume if resume is not None else out
        result = _core.train(keys, "" if config is None else str(config), "" if run_dir is None else str(run_dir),
                             bool(overwrite), resume is not None, source, bar, started)
    finally:
        if bar is not None:
            bar.close()
    if result["interrupted"]:
        raise KeyboardInterrupt(f"training stopped at step {result['env_steps']}; checkpoint written in "
                                f"{result['dir']}; continue with safesac.train(resume={result['dir']!r})")
    summary = dict(result["summary"])
    summary["dir"] = result["dir"]
    return summary


class Agent:
    """A run's trained agent. act(obs) takes one observation or a batch (N, obs_dim) and returns the
    action(s) in the environment's action space: [-1, 1] for our worlds, the Box bounds of a Python
    environment's. deterministic=True (the default) gives the mean action, as evaluation uses."""

    def __init__(self, run_dir, checkpoint=None, prefer_checkpoint=False):
        self.dir = str(run_dir)
        self._policy = _core.Policy(self.dir, [], "" if checkpoint is None else str(checkpoint), bool(prefer_checkpoint))
        self.env = self._policy.env
        self.source = self._policy.source
        self.obs_dim = self._policy.obs_dim
        self.act_dim = self._policy.act_dim
        recorded = adapter.recorded(self.dir)
        self._low = self._high = None
        if recorded is not None:
            self._low = np.asarray(recorded["action_low"], dtype=np.float32)
            self._high = np.asarray(recorded["action_high"], dtype=np.float32)

    def act(self, obs, deterministic=True):
        a = self._policy.act(np.ascontiguousarray(obs, dtype=np.float32), bool(deterministic))
        if self._low is not None:
            a = self._low + 0.5 * (a + 1.0) * (self._high - self._low)
        return a

    def config_yaml(self):
        return self._policy.config_yaml


def load(run_dir, checkpoint=None):
    """The trained agent of a run directory: agent.bin of a finished run, else its latest checkpoint
    (or the checkpoint file given)."""
    return Agent(run_dir, checkpoint)


def _eval_source(run_dir, env):
    recorded = adapter.recorded(run_dir)
    if recorded is None:
        if env is not None:
            raise ValueError(f"env: {run_dir} is a run on one of our worlds; it needs no env")
        return None
    return adapter.EnvSource(env if env is not None else recorded["id"])


def evaluate(run_dir, episodes=10, overrides=None, *, checkpoint=None, video=None, video_steps=0, video_episode=0,
             out=None, env=None, sampled=False):
    """`safesac eval`: the run's mean action over `episodes` episodes (on the run's evaluation seeds),
    written to DIR/eval.json (or `out`) and returned as a dict. overrides: env.* and seed only. A run on
    a Python environment is evaluated on `env` (default: a new one made from its recorded id).
    sampled=True: actions sampled as in training (`safesac eval --sampled`, DIR/eval_sampled.json).
    video: an MP4 of episode `video_episode` (default the first; the returned episode_costs say which to film)."""
    run_dir = str(run_dir)
    return _core.evaluate(run_dir, int(episodes), _overrides(overrides), "" if checkpoint is None else str(checkpoint),
                          "" if video is None else str(video), int(video_steps), int(video_episode),
                          "" if out is None else str(out),
                          _eval_source(run_dir, env), bool(sampled))


def export(run_dir, out, *, checkpoint=None, namespace="safesac_policy"):
    """`safesac export`: the run's deterministic policy as a self-contained C++17 header at `out`;
    returns a one-line description."""
    return _core.export(str(run_dir), str(out), "" if checkpoint is None else str(checkpoint), namespace)
