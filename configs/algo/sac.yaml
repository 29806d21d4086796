# Soft Actor-Critic. Keys are relative to algo.; see `safesac train --help` for all of them.
# Defaults follow the report's codebase: 2x128 ReLU MLPs, batch 256, Adam 3e-4 (eps 1e-5),
# global gradient-norm clip 0.5, gamma 0.99, tau 0.005, initial alpha 1.
actor_hidden: [128, 128]
critic_hidden: [128, 128]
batch_size: 256
gamma: 0.99
tau: 0.005
actor_lr: 3.0e-4
critic_lr: 3.0e-4
alpha_lr: 3.0e-4
