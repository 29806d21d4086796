# SafeSAC (the report's Algorithm 1, twin-Q form). Keys are relative to algo.
actor_hidden: [128, 128]
critic_hidden: [128, 128]   # also the safety critics
batch_size: 256
safety_model: classifier
classifier_hidden: [64, 64]
unsafe_fraction: 0.5
safety_discount: 0.99
p_min: 1.0e-3
beta_mode: budget
