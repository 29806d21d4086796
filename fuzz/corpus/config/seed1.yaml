algo: sac
env: pendulum_safe
train:
  total_steps: 1000
