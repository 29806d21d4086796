# SAC-Lagrangian baseline. Keys are relative to algo.
actor_hidden: [128, 128]
critic_hidden: [128, 128]
batch_size: 256
multiplier: plain
lambda_init: 0.0
# The same multiplier rate and cost horizon as SafeSAC's defaults (docs/results.md, session 3): a
# cost discount of 0.95 (0.99 froze cartpole_swingup_safe) and a rate of 0.02 per episode.
lambda_lr: 0.02
cost_gamma: 0.95
