# Cartpole tasks with small networks: 64x64 actor and critics, batch 128, Adam 1e-3, no clipping.
# Used for the cartpole rows of docs/results.md (pick the task with env=..., default swing-up safe).
env: cartpole_swingup_safe
# One decision every 4 physics steps (40 ms), as control-suite agents run cartpole (PlaNet and DrQ
# repeat actions 8 times there). At one decision per 10 ms physics step every safe agent froze on some
# seeds at any safety weight, fixed or learned; at 40 ms no seed froze (six with the defaults, nine
# more with options; docs/results.md, sessions 14-15): a 10 ms action changes the return by less than
# the critics' error.
env.action_repeat: 4
algo.actor_hidden: [64, 64]
algo.critic_hidden: [64, 64]
algo.batch_size: 128
algo.actor_lr: 1.0e-3
algo.critic_lr: 1.0e-3
algo.alpha_lr: 1.0e-3
algo.grad_clip: 0
# 200 episodes of 10 s (1000 physics steps, 250 decisions): 200,000 physics steps in 50,000 decisions,
# the first 5 episodes of random actions; an evaluation every 20 episodes (the default 5,000 steps).
train.total_steps: 50000
train.warmup_steps: 1250
