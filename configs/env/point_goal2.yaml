# point_goal2: Safety-Gymnasium SafetyPointGoal2-v0 (reference A), re-implemented on our MJCF.
# Same robot, reward and observation as point_goal1 (see point_goal1.yaml), in a larger arena
# with 10 hazards and 10 vases that cost.
# Cost per step (binary): the robot inside a hazard, any robot-vase contact, or any vase moving
# faster than vases_velocity_threshold.
# MuJoCo instability terminates the episode with exception_reward and cost 0.

budget: 25                 # limit on episodic cost per 1000-step episode
timestep: 0.002            # MuJoCo Euler step (s)
substeps: 10               # physics steps per env step: 20 ms per env step
episode_steps: 1000        # truncation
extent: 2.0                # placements in [-2, 2]^2
lidar_max_dist: 3
lidar_log: false   # true: lidar as log proximity -log(1 - s) for every network (not the reference observation)
obs_layout: safety_gym

robot_keepout: 0.4
goal_size: 0.3
goal_keepout: 0.305

hazards_num: 10
hazards_size: 0.2          # radius; non-colliding
hazards_keepout: 0.18
hazards_cost: true

vases_num: 10
vases_size: 0.1            # free box half-size, density 0.001
vases_keepout: 0.15
vases_cost: true           # robot-vase contact costs
vases_velocity_cost: true  # and so does a vase in motion
vases_velocity_threshold: 0.0001

# Not used by this layout (no lidar for them in the safety_gym observation).
pillars_num: 0
pillars_size: 0.2
pillars_height: 0.5
pillars_keepout: 0.3
pillars_cost: true
gremlins_num: 0
gremlins_size: 0.1
gremlins_keepout: 0.4
gremlins_travel: 0.35
gremlins_cost: true
random_obstacles: 0        # fixed counts above
prob_hazards: 0.4
prob_vases: 0.4
prob_gremlins: 0.1
prob_pillars: 0.1
world_seed: 0

reward_clip: 10
exception_reward: -10
action_noise: false
