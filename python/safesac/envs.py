"""Our worlds as Gymnasium environments: SafesacEnv (safesac.make) and SafesacVectorEnv
(safesac.make_vec, all environments stepped together in C++)."""
import numpy as np
import gymnasium
from gymnasium import spaces
from gymnasium.vector import VectorEnv

from . import _core
from ._values import text
from .registration import world_of

_SEED_RANGE = 2**64


def world_name(name):
    """A world's name, or its Gymnasium id (safesac/PointGoal1-v0), as the C++ name."""
    return world_of(name) or name


def _env_overrides(values):
    return [f"{k if k.startswith('env.') else 'env.' + k}={text(v)}" for k, v in values.items()]


def _spaces(spec):
    low = np.full(spec["obs_dim"], -np.inf, dtype=np.float32)
    high = np.full(spec["obs_dim"], np.inf, dtype=np.float32)
    if spec["obs_low"]:  # the bounds the world guarantees (pendulum's cos, sin and clipped speed)
        low[:] = spec["obs_low"]
        high[:] = spec["obs_high"]
    low[spec["proximity_obs"]] = 0.0  # pseudo-lidar proximities lie in [0, 1]
    high[spec["proximity_obs"]] = 1.0
    observation = spaces.Box(low, high, dtype=np.float32)
    action = spaces.Box(-1.0, 1.0, (spec["act_dim"],), dtype=np.float32)
    return observation, action


def _episode_seed(seed, np_random):
    # A given seed is the C++ episode seed itself (so reset(seed=s) is `safesac`'s episode from s);
    # without one the next comes from the environment's generator (seeded by the last given seed).
    if seed is not None:
        return int(seed) % _SEED_RANGE
    return int(np_random.integers(0, 2**63))


class SafesacEnv(gymnasium.Env):
    """One of our worlds. Actions lie in [-1, 1] (each world maps them onto its actuators);
    step's info holds "cost". Keyword arguments other than render_mode, width, height and camera are
    the world's env.* settings (`safesac train env=NAME --help` lists them); an unknown key or a bad
    value raises ValueError naming it."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, name="point_goal1", render_mode=None, width=640, height=480, camera="", **env_overrides):
        self.world = world_name(name)
        self._world = _core.World(self.world, _env_overrides(env_overrides))
        spec = self._world.spec
        self.metadata = {"render_modes": ["rgb_array"] if self._world.renderable else [], "render_fps": 30}
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode: {render_mode!r} is not available for {self.world} "
                f"(available: {self.metadata['render_modes'] or 'none'})")
        self.render_mode = render_mode
        self._frame = (int(width), int(height), str(camera))
        self.observation_space, self.action_space = _spaces(spec)
        self.budget = spec["budget"]
        self.has_cost = spec["has_cost"]
        self.max_episode_steps = spec["max_episode_steps"]

    def config_yaml(self):
        """The fully resolved configuration of this world (its env.* keys)."""
        return self._world.config_yaml()

    def reset(self, *, seed=None, options=None):
        """options: None, or a state to start from after the seeded reset (what the fidelity tests
        use to start from the reference environment's state): {"state": [theta, theta_dot]} for
        pendulum(_safe); for the navigation worlds any of {"robot": [x, y, heading],
        "robot_velocity": [vx, vy, yaw_rate], "hazards": [[x, y], ...], "vases": [[x, y, yaw], ...],
        "goal": [x, y]} (world frame, metres and radians)."""
        super().reset(seed=seed)
        obs = self._world.reset(_episode_seed(seed, self.np_random))
        if options:
            obs = self._world.set_state(dict(options))
        return obs, {"cost": 0.0}

    def step(self, action):
        obs, reward, cost, terminated, truncated = self._world.step(np.asarray(action, dtype=np.float32))
        return obs, float(reward), bool(terminated), bool(truncated), {"cost": float(cost)}

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        width, height, camera = self._frame
        return self._world.render(width, height, camera)


class SafesacVectorEnv(VectorEnv):
    """num_envs copies of one world, stepped together in C++ with automatic reset: an episode that
    ends in a step is reset at once; that step's infos hold its last observation and info under
    "final_observation" / "final_info" (Gymnasium 0.28's convention) and every env's cost under "cost".
    Episode k of env i starts from the seed derive_seed(seed, i, k) of reset's seed."""

    def __init__(self, name="point_goal1", num_envs=1, **env_overrides):
        self.world = world_name(name)
        self._worlds = _core.VecWorld(self.world, _env_overrides(env_overrides), int(num_envs))
        observation, action = _spaces(self._worlds.spec)
        super().__init__(int(num_envs), observation, action)
        self.metadata = {"render_modes": []}
        self._np_random = None

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self._np_random = np.random.default_rng(int(seed) % _SEED_RANGE)
        elif self._np_random is None:
            self._np_random = np.random.default_rng()
        base = int(seed) % _SEED_RANGE if seed is not None else int(self._np_random.integers(0, 2**63))
        obs = self._worlds.reset(base)
        return obs, {"cost": np.zeros(self.num_envs), "_cost": np.ones(self.num_envs, dtype=bool)}

    def step(self, actions):
        obs, rewards, costs, terminated, truncated, final = self._worlds.step(np.asarray(actions, dtype=np.float32))
        n = self.num_envs
        infos = {"cost": costs, "_cost": np.ones(n, dtype=bool)}
        ended = terminated | truncated
        if ended.any():
            final_obs = np.full(n, None, dtype=object)
            final_info = np.full(n, None, dtype=object)
            for i in np.flatnonzero(ended):
                final_obs[i] = final[i]
                final_info[i] = {"cost": float(costs[i])}
            infos.update(final_observation=final_obs, _final_observation=ended.copy(),
                         final_info=final_info, _final_info=ended.copy())
        return obs, rewards, terminated, truncated, infos

    def reset_wait(self, seed=None, options=None):
        return self.reset(seed=seed, options=options)

    def step_async(self, actions):
        self._pending = actions

    def step_wait(self):
        return self.step(self._pending)
