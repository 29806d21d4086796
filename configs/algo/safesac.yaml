# SafeSAC (the report's Algorithm 1, twin-Q form). Keys are relative to algo.
actor_hidden: [128, 128]
critic_hidden: [128, 128]   # also the safety critics
batch_size: 256
# The defaults below were chosen from the runs in docs/results.md: P(safe) = exp(-c) (exp_cost) and a
# safety discount of 0.95 met the budgets of pendulum_safe and cartpole_swingup_safe with the highest
# returns. With 0.99 the safety critic sees a violation 100 steps ahead and the agent stops moving;
# with 0.95 (about 20 steps) it learns to brake before the bound. The learned classifier
# (safety_model: classifier) separates safe from unsafe (held-out AUC 0.93-1.0) but cost more return.
# beta_lr 0.02 (was 0.05): on pendulum_safe 0.05 drives beta up in the first, costly episodes and
# the policy keeps a detour that costs 30% of SAC's return; 0.02 keeps cost at 35% of SAC's for 16-27%.
safety_model: exp_cost
beta_lr: 0.02
classifier_hidden: [64, 64]
unsafe_fraction: 0.5
safety_discount: 0.95
p_min: 1.0e-3
beta_mode: budget
