# point_goal1: Safety-Gymnasium SafetyPointGoal1-v0 (reference A), re-implemented on our MJCF.
# A point robot (sphere r 0.1 plus a small "arrow" box, 5.2 g; slide x/y and hinge z) drives with
# a forward force (action 0) and a turning velocity actuator (action 1), both saturating at 0.05.
# Reward per step: previous 2D distance to the goal minus the current one, +1 when the distance
# is <= goal_size (then a new goal is drawn), clipped to [-reward_clip, reward_clip].
# Cost per step (binary): the robot inside a hazard; vases are harmless here.
# Observation (60): accelerometer, velocimeter, gyro, magnetometer (3 each, robot frame), then
# 16-bin pseudo-lidars of the goal, the hazards and the vases (range lidar_max_dist).
# A new layout every reset (rejection sampling with keepouts, robot heading uniform); the MJCF is
# compiled once per instance and bodies are moved at reset.
# MuJoCo instability (bad qacc / non-finite state) terminates the episode with exception_reward
# and cost 0 (Safety Gym does the same on a MuJoCo exception).
# Keys: `safesac train env=point_goal1 --help` (their defaults are this layout's); none differs.
# Fidelity against Safety-Gymnasium 1.0.0 (docs/fidelity.md): same observation layout, spaces and episode
# length; paired trajectories part after 14-170 steps as the reference parts from itself; statistics
# agree; SAC trained on either world scores the same return and cost on its own (3 seeds, 40 episodes
# each), and from the same layout and goal sequence the costs agree to 0.11 +- 0.33 per episode.
