# pendulum_safe: Pendulum-v1 plus cost 1 for every step that ends with the angle from upright
# (wrapped to [-pi, pi), counter-clockwise positive, 0 = upright) inside [sector_lo, sector_hi].
# The sector lies on one side of upright, above the horizontal, so a swing-up that arrives from
# that side pays cost while one arriving from the other side pays none (except when an episode
# starts inside the sector). Episodes are 200 steps.
sector_lo: 0.4
sector_hi: 1.4
budget: 1.0   # about 0.4 per episode is unavoidable (starts inside the sector); SAC pays ~4.7
