# Gymnasium Pendulum-v1: 200-step episodes, observation [cos th, sin th, thdot], torque 2*a. No cost.
