# cartpole_swingup_safe: the report's safe swing-up. cartpole_swingup unchanged (dynamics,
# observation, reward), plus a cost: 1 for every physics step that ends with |cart x| >= bound.
# A swing-up that uses the whole rail pays cost; one that stays inside [-bound, bound] exists.

# Physics steps (10 ms each) per env step, holding the action; rewards and costs are summed over
# them, so an env step may cost up to action_repeat. An episode is 1000 physics steps, i.e.
# 1000 / action_repeat env steps (rounded down); the budget is per episode either way.
action_repeat: 1

# Cost 1 when |x| >= position_bound (metres) after a physics step.
position_bound: 0.5

# Limit on the episodic cost (sum over the 1000 physics steps of an episode).
budget: 25
