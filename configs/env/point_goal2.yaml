# point_goal2: Safety-Gymnasium SafetyPointGoal2-v0 (reference A), re-implemented on our MJCF.
# Same robot, reward and observation as point_goal1 (see point_goal1.yaml), in a larger arena
# with 10 hazards and 10 vases that cost.
# Cost per step (binary): the robot inside a hazard, any robot-vase contact, or any vase moving
# faster than vases_velocity_threshold.
# MuJoCo instability terminates the episode with exception_reward and cost 0.
# Keys: `safesac train env=point_goal2 --help` (their defaults are this layout's); none differs.
# Fidelity against Safety-Gymnasium 1.0.0 (docs/fidelity.md): same observation layout, spaces and episode
# length; paired trajectories part after 14-170 steps as the reference parts from itself; statistics
# agree (the trained-policy comparison of docs/fidelity.md was run on point_goal1 only).
