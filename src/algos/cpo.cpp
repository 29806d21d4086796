#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positives in Eigen's AVX-512 code
#endif
#include "algos/cpo.hpp"

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <utility>

#include "algos/multiplier.hpp"
#include "algos/policy_surrogate.hpp"
#include "base/binary_io.hpp"
#include "nn/diag_gaussian.hpp"
#include "nn/flat_params.hpp"

namespace ss {

void add_cpo_keys(Schema& s) {
  add_onpolicy_keys(s);
  add_budget_key(s);
  s.real("algo.max_kl", 0.01, 1e-9, 10.0, "trust-region radius delta on KL(pi_old || pi) (OmniSafe CPO target_kl: 0.01)");
  s.integer("algo.cg_iters", 15, 1, 1000, "conjugate-gradient iterations per solve (OmniSafe: 15)");
  s.real("algo.cg_damping", 0.1, 0.0, 1e3, "damping: CG solves (F + damping I) x = g (OmniSafe: 0.1)");
  s.integer("algo.fvp_stride", 1, 1, 1000, "the Fisher averages over every k-th rollout observation (OmniSafe fvp_sample_freq: 1)");
  s.integer("algo.line_search_steps", 20, 1, 1000,
            "backtracking trials of the line search (OmniSafe's CPO passes total_steps=20)");
  s.real("algo.line_search_decay", 0.8, 1e-3, 0.999, "step fraction factor per trial (OmniSafe: 0.8)");
  // Why: the cost surrogate is a mean over steps of rho A_c, which predicts the change of the cost per step;
  // an episode of T steps changes by T times that. OmniSafe compares it with the episodic Jc - d as is, so
  // any violation of a few cost units lies outside every trust region (recovery) and any slack inside
  // it never binds: a bang-bang rule. CPO's authors' own code (safety-starter-agents) divides c by the mean
  // episode length instead, which keeps the linear model's prediction and the constraint in one unit.
  s.string("algo.constraint_units", "episode", {"episode", "step"},
           "units of the linearised constraint c + b^T s <= 0: episode (c = Jc - d, OmniSafe) or step (c = "
           "(Jc - d) / T with T the episode length, safety-starter-agents)");
  s.legacy("algo.constraint_units", std::string("episode"));  // runs before session 17
  // Why: a linear model that over-predicts the cost's fall leaves Jc over the budget epoch after epoch with
  // nothing to correct it (point_goal1, session 17); an integral of the violation (safety-starter-agents'
  // learned margin) tightens the constraint until the measured cost, not the predicted one, is at the budget.
  s.real("algo.cost_margin_lr", 0.0, 0.0, 1e3,
         "c = Jc - d + m, with the margin m <- max(0, m + rate clip(Jc - d, -d, d)) after each epoch, in cost units "
         "(0: no margin)");
}

CpoConfig cpo_config_from(const Config& cfg, const EnvSpec& spec) {
  CpoConfig c{};
  c.core = onpolicy_core_config_from(cfg);
  c.budget = budget_from(cfg, spec.budget);
  c.constraint_scale =
      cfg.get_string("algo.constraint_units") == "step" ? 1.0 / std::max(1, spec.max_episode_steps) : 1.0;
  c.margin_lr = cfg.get_real("algo.cost_margin_lr");
  c.max_kl = cfg.get_real("algo.max_kl");
  c.cg.max_iterations = static_cast<int>(cfg.get_int("algo.cg_iters"));
  c.cg_damping = static_cast<float>(cfg.get_real("algo.cg_damping"));
  c.fvp_stride = static_cast<int>(cfg.get_int("algo.fvp_stride"));
  c.line_search.max_steps = static_cast<int>(cfg.get_int("algo.line_search_steps"));
  c.line_search.decay = cfg.get_real("algo.line_search_decay");
  c.line_search.max_kl = c.max_kl;
  return c;
}

double next_cost_margin(double margin, double violation, double budget, double rate) {
  // Why the clip: the first epochs of a run cost many budgets (cartpole: 27), and their full violation wound
  // the margin up to 4 budgets, which then froze the policy for the rest of the run (session 18).
  const double bound = std::max(budget, 1.0);
  return std::max(0.0, margin + rate * std::clamp(violation, -bound, bound));
}

namespace {
int fvp_batch(const CpoConfig& c) { return (c.core.rollout_steps + c.fvp_stride - 1) / c.fvp_stride; }
}  // namespace

Cpo::Cpo(const CpoConfig& cfg, const EnvSpec& spec, uint64_t seed)
    : OnPolicyCore(cfg.core, spec, seed),
      cpo_(cfg),
      fisher_(mean_.shape(), fvp_batch(cfg)),
      fvp_obs_(cfg.fvp_stride > 1 ? nn::Matrix(spec.obs_dim, fvp_batch(cfg)) : nn::Matrix()),
      cg_ws_(fisher_.size()),
      mean_grad_(mean_.shape()),
      grad_log_std_(spec.act_dim),
      log_prob_(1, cfg.core.rollout_steps),
      grad_log_prob_(1, cfg.core.rollout_steps),
      grad_mean_(spec.act_dim, cfg.core.rollout_steps) {
  for (nn::Vector* v : {&theta_old_, &g_, &b_, &x_, &p_, &step_, &trial_}) v->setZero(fisher_.size());
}

// ---------------------------------------------------------------------------------------------
// One epoch, as in the pseudocode above.
void Cpo::learn(RolloutBuffer& rollout, nn::ConstMatrixRef raw_last_obs) {
  estimate_advantages(rollout, raw_last_obs);
  remember_old_policy(rollout);
  nn::get_flat(mean_, log_std_, theta_old_);
  SurrogateValues before;
  before.reward = surrogate_gradient(rollout, rollout.adv_reward(), g_);
  before.cost = surrogate_gradient(rollout, rollout.adv_cost(), b_);

  if (cpo_.fvp_stride > 1)
    for (Eigen::Index j = 0; j < fvp_obs_.cols(); ++j) fvp_obs_.col(j) = rollout.obs().col(j * cpo_.fvp_stride);
  fisher_.linearize(mean_, log_std_, cpo_.fvp_stride > 1 ? nn::ConstMatrixRef(fvp_obs_) : nn::ConstMatrixRef(rollout.obs()));
  const nn::CgResult cg_g = solve(g_, x_);
  const nn::CgResult cg_b = solve(b_, p_);

  const double jc = rollout.episodes().mean_cost();
  if (std::isfinite(jc)) last_episode_cost_ = jc;
  const double violation = (std::isfinite(last_episode_cost_) ? last_episode_cost_ : 0.0) - cpo_.budget;
  const double c = (violation + margin_) * cpo_.constraint_scale;
  if (std::isfinite(jc)) margin_ = next_cost_margin(margin_, violation, cpo_.budget, cpo_.margin_lr);
  const bool finite = x_.allFinite() && p_.allFinite() && g_.allFinite() && b_.allFinite();
  CpoDirection dir;
  bool have_direction = false;
  if (finite) {
    try {
      dir = cpo_direction(cpo_quadratic(g_, b_, x_, p_), c, cpo_.max_kl);
      have_direction = true;
    } catch (const std::invalid_argument&) {
      // F not positive definite along g or b in float arithmetic: no trustworthy step this epoch.
    }
  }
  if (have_direction) {
    cpo_step(dir, x_, p_, step_);
    const LineSearchResult ls = cpo_line_search(cpo_.line_search, before, c, is_recovery(dir.kase),
                                                [&](double f) { return try_step(rollout, f); });
    set_params(ls.accepted ? ls.fraction : 0.0);
    case_.add(static_cast<double>(static_cast<int>(dir.kase)));
    lambda_star_.add(dir.lambda);
    nu_star_.add(dir.nu);
    fraction_.add(ls.fraction);
    trials_.add(ls.trials);
    accepted_.add(ls.accepted ? 1.0 : 0.0);
    if (ls.accepted) {
      kl_.add(ls.at.kl);
      reward_surrogate_change_.add(ls.at.reward - before.reward);
      cost_surrogate_change_.add(ls.at.cost - before.cost);
    }
  } else {
    set_params(0.0);
    ++skipped_steps_;
  }
  cg_residual_.add(std::max(cg_g.relative_residual, cg_b.relative_residual));
  cg_iterations_.add(cg_g.iterations + cg_b.iterations);
  c_.add(c);

  minibatch_passes(rollout, nullptr);
}

double Cpo::surrogate_gradient(const RolloutBuffer& rollout, const nn::Vector& advantage, nn::Vector& grad) {
  const int64_t n = rollout.shape().size();
  // rollout_ws_ holds the forward pass at theta_old (remember_old_policy), old_means_ its output.
  nn::diag_gaussian_log_prob(old_means_, log_std_, rollout.action(), log_prob_);
  const double value = ratio_surrogate(log_prob_.data(), rollout.log_prob().data(), advantage.data(), n,
                                       grad_log_prob_.data());
  nn::diag_gaussian_log_prob_backward(old_means_, log_std_, rollout.action(), grad_log_prob_, grad_mean_,
                                      grad_log_std_);
  nn::backward(mean_, rollout_ws_, grad_mean_, &mean_grad_, nullptr);
  nn::get_flat(mean_grad_, grad_log_std_, grad);
  return value;
}

nn::CgResult Cpo::solve(const nn::Vector& v, nn::Vector& x) {
  auto fvp = [&](const nn::Vector& in, nn::Vector& out) { fisher_.apply(in, out, cpo_.cg_damping); };
  return nn::conjugate_gradient(fvp, v, x, cg_ws_, cpo_.cg);
}

void Cpo::set_params(double fraction) {
  if (fraction == 0.0) {
    nn::set_flat(theta_old_, mean_, log_std_);
    return;
  }
  const float f = static_cast<float>(fraction);
  trial_ = theta_old_ + f * step_;
  nn::set_flat(trial_, mean_, log_std_);
}

SurrogateValues Cpo::try_step(const RolloutBuffer& rollout, double fraction) {
  set_params(fraction);
  const int64_t n = rollout.shape().size();
  const nn::Matrix& mean = rollout_means(rollout);
  nn::diag_gaussian_log_prob(mean, log_std_, rollout.action(), log_prob_);
  SurrogateValues v;
  v.reward = ratio_surrogate(log_prob_.data(), rollout.log_prob().data(), rollout.adv_reward().data(), n, nullptr);
  v.cost = ratio_surrogate(log_prob_.data(), rollout.log_prob().data(), rollout.adv_cost().data(), n, nullptr);
  v.kl = nn::diag_gaussian_mean_kl(old_means_, old_log_std_, mean, log_std_);
  return v;
}

void Cpo::write_extra_metrics(MetricsRow& row) {
  const std::pair<const char*, MeanAccumulator*> epoch_means[] = {
      {"cpo/case", &case_},
      {"cpo/lambda", &lambda_star_},
      {"cpo/nu", &nu_star_},
      {"cpo/c", &c_},
      {"cpo/step_fraction", &fraction_},
      {"cpo/line_search_trials", &trials_},
      {"cpo/accepted", &accepted_},
      {"cpo/reward_surrogate_change", &reward_surrogate_change_},
      {"cpo/cost_surrogate_change", &cost_surrogate_change_},
      {"cpo/cg_residual", &cg_residual_},
      {"cpo/cg_iterations", &cg_iterations_},
      {"kl", &kl_}};
  for (const auto& [name, mean] : epoch_means) {
    row.set(name, mean->mean());
    mean->reset();
  }
  row.set("budget", cpo_.budget);
  if (cpo_.margin_lr > 0) row.set("cpo/margin", margin_);
  row.set("skipped_policy_steps", static_cast<double>(skipped_steps_));
}

// The margin is written only by runs that learn one, so that checkpoints of runs without it keep their layout.
void Cpo::save_extra(std::ostream& out) const {
  write_pods(out, last_episode_cost_, skipped_steps_);
  if (cpo_.margin_lr > 0) write_pods(out, margin_);
}
void Cpo::load_extra(std::istream& in) {
  read_pods(in, last_episode_cost_, skipped_steps_);
  if (cpo_.margin_lr > 0) read_pods(in, margin_);
}

void Cpo::save_extra_epoch_state(std::ostream& out) const {
  write_pods(out, case_, lambda_star_, nu_star_, c_, fraction_, trials_, accepted_, reward_surrogate_change_,
             cost_surrogate_change_, cg_residual_, cg_iterations_, kl_);
}
void Cpo::load_extra_epoch_state(std::istream& in) {
  read_pods(in, case_, lambda_star_, nu_star_, c_, fraction_, trials_, accepted_, reward_surrogate_change_,
            cost_surrogate_change_, cg_residual_, cg_iterations_, kl_);
}

}  // namespace ss
