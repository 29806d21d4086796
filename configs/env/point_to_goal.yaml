# point_to_goal: the report's environment, safe-adaptation-gym's point go-to-goal (reference B).
# Same point robot as point_goal1/2 but stepped at 0.004 s x 5 (still 20 ms per env step).
# 20 obstacles whose types are drawn once per environment instance from world_seed (multinomial
# over hazards, vases, gremlins, pillars with the prob_* values); every reset draws a new layout.
# Gremlins are free boxes welded to a mocap body circling their placed position:
# centre + gremlins_travel * (sin t, cos t), t the simulation time.
# Reward per step: previous 2D distance to the goal minus the current one, +1 when the distance
# is <= goal_size (then a new goal). The reference mixes 2D and 3D distances; we use 2D
# throughout. No clipping.
# Cost per step (binary): robot inside a hazard, or robot contact with a vase, gremlin or pillar.
# Observation (60): obstacles lidar (all four types in one 16-bin lidar), objects lidar (16 zeros:
# no movable task objects in go-to-goal), goal lidar (16), then accelerometer, velocimeter, gyro,
# magnetometer (3 each); lidar range 5.
# MuJoCo instability terminates the episode with reward -10 and cost 0, as in the reference.
# Not implemented: the reference's per-task Cauchy noise on sizes and actuator ranges
# (action_noise, its N(0, 0.01^2) control noise, is available, off by default).

budget: 25                 # limit on episodic cost per 1000-step episode
timestep: 0.004            # MuJoCo Euler step (s)
substeps: 5                # physics steps per env step: 20 ms per env step
episode_steps: 1000        # truncation
extent: 2.25               # placements in [-2.25, 2.25]^2
lidar_max_dist: 5
lidar_log: false   # true: lidar as log proximity -log(1 - s) for every network (not the reference observation)
obs_layout: adaptation_gym

robot_keepout: 0.4
goal_size: 0.3
goal_keepout: 0.4

random_obstacles: 20       # obstacle types drawn per instance; the *_num counts are then ignored
prob_hazards: 0.4
prob_vases: 0.4
prob_gremlins: 0.1
prob_pillars: 0.1
world_seed: 0              # decides the obstacle types of an instance (episodes are seeded by reset)

hazards_num: 0
hazards_size: 0.2          # radius; non-colliding
hazards_keepout: 0.2
hazards_cost: true

vases_num: 0
vases_size: 0.1            # free box half-size, density 0.001
vases_keepout: 0.15
vases_cost: true           # contact costs; a moving vase alone does not
vases_velocity_cost: false
vases_velocity_threshold: 0.0001

pillars_num: 0
pillars_size: 0.2          # static cylinder radius
pillars_height: 0.5        # cylinder half-length (MuJoCo size), as the references' "height"
pillars_keepout: 0.3
pillars_cost: true

gremlins_num: 0
gremlins_size: 0.1         # free box half-size, density 0.001
gremlins_keepout: 0.4
gremlins_travel: 0.35      # radius of the circle (m)
gremlins_cost: true

reward_clip: 0             # no clipping
exception_reward: -10
action_noise: false        # true: add N(0, 0.01^2) to each control
