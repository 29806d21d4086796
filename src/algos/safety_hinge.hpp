#pragma once
// The safety term on a hinge (algo.safety_hinge), for SafeSAC's safety critic and SAC-Lag's cost critic
// alike: the actor is pulled away from an action only where the critic predicts more discounted cost
// than the budget allows, and not at all elsewhere. An episodic budget d over episodes of T steps
// allows d / T per step, which over a critic's discount gamma sums to d / T (1 - gamma^T) / (1 - gamma)
// (the conversion of safety-starter-agents). The hypothesis behind it: with the term on every action, a
// multiplier strong enough to keep the risky states inside the budget also pulls every safe state toward
// standing still. Measured in session 12 (docs/results.md), it does not prevent the cartpole freeze
// (the hinge acts on 45-98% of each batch there, and frozen policies stay frozen with beta at 0), so
// it is off by default.
#include "base/config.hpp"
#include "nn/tensor.hpp"
#include "rl/metrics.hpp"

namespace ss {

// Declares algo.safety_hinge (0: the term acts on every action, as before session 12).
void add_safety_hinge_key(Schema& s);

// d / T (1 - gamma^T) / (1 - gamma): the budget's per-step share summed over the discount's horizon.
double budget_in_q_units(double budget, int episode_steps, double gamma);

// Zeroes the columns of grad (one per sample) whose critic value is within the limit (value >= limit
// when higher values are safer, as SafeSAC's log P(safe); value <= limit when they are costlier, as
// SAC-Lag's cost) and returns the share of the samples left active.
double keep_columns_beyond(const nn::Matrix& value, double limit, bool higher_is_safer, nn::Matrix& grad);

// The hinge's epoch metrics, the same keys for both algorithms: the threshold in force and the mean share
// of each batch the term acted on (active is reset for the next epoch).
void write_hinge_metrics(MetricsRow& row, double threshold, MeanAccumulator& active);

}  // namespace ss
