# SAC-Lagrangian baseline. Keys are relative to algo.
actor_hidden: [128, 128]
critic_hidden: [128, 128]
batch_size: 256
multiplier: plain
lambda_init: 0.0
lambda_lr: 0.05
