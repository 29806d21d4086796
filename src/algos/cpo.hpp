#pragma once
// Constrained Policy Optimization (Achiam et al. 2017, algorithm 1; OmniSafe's CPO). Each epoch, from the
// rollout of pi_old (parameters theta_old):
//   1. advantages: GAE(lambda), reward standardised, cost centred          (OnPolicyCore::estimate_advantages)
//   2. g, b: gradients at theta_old of the reward surrogate mean(rho A_r) and of the cost surrogate mean(rho A_c)
//   3. x = H^-1 g, p = H^-1 b by conjugate gradient on exact Fisher-vector products, H = F + damping I
//      (nn/gaussian_fisher.hpp, nn/conjugate_gradient.hpp)
//   4. c = Jc - d + m from the epoch's mean episodic cost Jc and a learned margin m (0 unless
//      algo.cost_margin_lr > 0), divided by the episode length T with algo.constraint_units=step (the units
//      of the per-step surrogate); the step s solving  max g^T s  subject to
//      c + b^T s <= 0 and s^T H s / 2 <= delta, from the dual, or the recovery step when no point of the trust
//      region is feasible                                                   (algos/cpo_direction.hpp)
//   5. backtracking line search along s: the largest fraction 0.8^k whose KL(pi_old || pi) <= delta and whose
//      surrogates improve (reward up and cost within the slack; in recovery: cost down) (algos/cpo_line_search.hpp)
//   6. the critics: update_iters passes of minibatch regression on their lambda-returns
// Without a finished episode in the epoch, Jc is the last epoch's (or 0 before any).
#include "algos/cpo_direction.hpp"
#include "algos/cpo_line_search.hpp"
#include "algos/onpolicy.hpp"
#include "nn/conjugate_gradient.hpp"
#include "nn/gaussian_fisher.hpp"

namespace ss {

struct CpoConfig {
  OnPolicyCoreConfig core;
  double budget;
  double constraint_scale = 1.0;  // c = (Jc - d) * this: 1 (episodic units) or 1 / T (per-step units)
  double margin_lr = 0.0;  // the margin's rate: m <- max(0, m + margin_lr clip(Jc - d, -d, d)) each epoch (0: none)
  double max_kl;       // delta
  nn::CgConfig cg;
  float cg_damping;
  int fvp_stride;      // the Fisher averages over every fvp_stride-th observation of the rollout
  LineSearchConfig line_search;
};

void add_cpo_keys(Schema& s);  // with the core's (add_onpolicy_keys)
CpoConfig cpo_config_from(const Config& cfg, const EnvSpec& spec);
// The learned margin after an epoch whose episodes exceeded the budget by `violation` (negative: under it),
// counted at most one budget either way.
double next_cost_margin(double margin, double violation, double budget, double rate);

class Cpo : public OnPolicyCore {
 public:
  Cpo(const CpoConfig& cfg, const EnvSpec& spec, uint64_t seed);
  void learn(RolloutBuffer& rollout, nn::ConstMatrixRef raw_last_obs) override;

 protected:
  void save_extra(std::ostream& out) const override;
  void load_extra(std::istream& in) override;
  void save_extra_epoch_state(std::ostream& out) const override;
  void load_extra_epoch_state(std::istream& in) override;
  void write_extra_metrics(MetricsRow& row) override;

 private:
  // The surrogates' gradient with respect to theta at theta_old (after remember_old_policy): `advantage` is
  // A_r for g, A_c for b. Returns the surrogate's value.
  double surrogate_gradient(const RolloutBuffer& rollout, const nn::Vector& advantage, nn::Vector& grad);
  // x = H^-1 v.
  nn::CgResult solve(const nn::Vector& v, nn::Vector& x);
  // The policy at theta_old + fraction * step_, and its surrogates there.
  SurrogateValues try_step(const RolloutBuffer& rollout, double fraction);
  void set_params(double fraction);

  CpoConfig cpo_;
  double last_episode_cost_ = NAN;
  double margin_ = 0.0;  // added to c; grows while the episodes stay over the budget
  nn::GaussianFisher fisher_;
  nn::Matrix fvp_obs_;  // the observations the Fisher averages over, when fvp_stride > 1
  nn::CgWorkspace<float> cg_ws_;
  nn::Vector theta_old_, g_, b_, x_, p_, step_, trial_;
  nn::MlpParams mean_grad_;
  nn::Vector grad_log_std_;
  nn::Matrix log_prob_, grad_log_prob_, grad_mean_;
  int64_t skipped_steps_ = 0;
  MeanAccumulator case_, lambda_star_, nu_star_, fraction_, trials_, kl_, cost_surrogate_change_,
      reward_surrogate_change_, cg_residual_, cg_iterations_, accepted_, c_;
};

}  // namespace ss
