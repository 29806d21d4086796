#pragma once
// Two Q-networks Q1, Q2 over [x; a] with target copies: the shared machinery of SAC's reward critics,
// SafeSAC's safety critics and SAC-Lagrangian's cost critics. The pessimistic combination is the
// minimum for values to be maximised (reward, log-safety) and the maximum for costs.
#include <iosfwd>
#include <vector>

#include "core/rng.hpp"
#include "nn/adam.hpp"
#include "nn/mlp.hpp"

namespace ss {

enum class Pessimism { min, max };

struct CriticConfig {
  std::vector<int> hidden;
  nn::Activation activation = nn::Activation::relu;
  nn::AdamConfig adam;
};

class TwinCritic {
 public:
  TwinCritic(int obs_dim, int act_dim, const CriticConfig& cfg, int batch, Pessimism pessimism, Rng& rng);

  // out (1 x B) <- pessimistic combination of the target critics at xa ([x; a], (D + A) x B).
  void target_value(nn::ConstMatrixRef xa, nn::Matrix& out);
  // One regression step of both online critics toward y (1 x B), loss mean (Q - y)^2 per critic.
  // Returns false (and leaves the parameters unchanged) if any gradient is non-finite.
  bool update(nn::ConstMatrixRef xa, nn::ConstMatrixRef y);
  // value (1 x B) <- pessimistic combination of the online critics at xa, and
  // grad_action (A x B) <- d value / d a per sample.
  void value_and_action_grad(nn::ConstMatrixRef xa, nn::Matrix& value, nn::Matrix& grad_action);
  void update_targets(float tau);

  double last_loss() const { return last_loss_; }
  double last_mean() const { return last_mean_; }

  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  void combine(const nn::Matrix& a, const nn::Matrix& b, nn::Matrix& out) const;

  int obs_dim_, act_dim_;
  Pessimism pessimism_;
  nn::MlpParams q_[2], target_[2], grad_[2];
  nn::Adam adam_[2];
  // One workspace per critic, shared by its online and target network: every call consumes the
  // activations it computes before returning (target_value() only needs the outputs), so the target
  // passes need no activations of their own (half the memory traffic of separate workspaces).
  nn::MlpWorkspace ws_[2];
  nn::Matrix dout_[2];
  // value_and_action_grad: the samples for which critic k is the pessimistic one, d value/dQ_k = 1 for
  // them, and dQ_k/da of those samples (compact, A x count).
  std::vector<int> selected_[2];
  nn::Matrix ones_, grad_sel_[2];
  double last_loss_ = 0.0, last_mean_ = 0.0;
};

}  // namespace ss
