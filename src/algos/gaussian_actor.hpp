#pragma once
// The policy: an MLP producing a tanh-squashed diagonal Gaussian, with its optimiser, a training-batch
// workspace (sample -> backward through the reparameterised sample) and acting workspaces per batch size.
#include <iosfwd>
#include <map>
#include <vector>

#include "base/rng.hpp"
#include "nn/adam.hpp"
#include "nn/mlp.hpp"
#include "nn/squashed_gaussian.hpp"

namespace ss {

struct ActorConfig {
  std::vector<int> hidden;
  nn::Activation activation;
  nn::AdamConfig adam;
  nn::SquashedGaussianConfig head;
};

class GaussianActor {
 public:
  GaussianActor(int obs_dim, int act_dim, const ActorConfig& cfg, int batch, Rng& rng);

  // a ~ pi(.|obs) for a training batch (obs_dim x batch); results in action() and log_prob().
  void sample(nn::ConstMatrixRef obs, Rng& rng);
  const nn::Matrix& action() const { return work_.action; }      // act_dim x batch
  const nn::Matrix& log_prob() const { return work_.log_prob; }  // 1 x batch
  // tanh of the mean of the last sample()'s Gaussians (act_dim x batch): the deterministic policy at the
  // same observations, without a second forward pass.
  void mean_of_last_sample(nn::MatrixRef action) const;

  // Backpropagates dL/da and dL/dlog_prob through the last sample() and takes an Adam step.
  // Returns false (parameters unchanged) on a non-finite gradient.
  bool step(nn::ConstMatrixRef grad_action, nn::ConstMatrixRef grad_log_prob);

  // Acting on any number of observations; allocates a workspace the first time a batch size is seen.
  void act(nn::ConstMatrixRef obs, nn::MatrixRef action, bool deterministic, Rng& rng);

  const nn::MlpParams& params() const { return params_; }
  int act_dim() const { return act_dim_; }

  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  struct ActWorkspace {
    nn::MlpWorkspace net;
    nn::SquashedGaussianWork head;
  };

  int obs_dim_, act_dim_;
  ActorConfig cfg_;
  nn::MlpParams params_, grad_;
  nn::Adam adam_;
  nn::MlpWorkspace ws_;
  nn::SquashedGaussianWork work_;
  nn::Matrix grad_head_;
  std::map<int, ActWorkspace> act_ws_;
};

// Automatic entropy temperature: learns log alpha with loss -log_alpha * (log_prob + target_entropy).
class Temperature {
 public:
  Temperature(double initial_alpha, double target_entropy, bool learn, nn::AdamConfig adam);
  double alpha() const;
  void update(const nn::Matrix& log_prob);
  void save(std::ostream& out) const;  // log alpha and its optimiser
  void load(std::istream& in);
  double log_alpha = 0.0;
  double target_entropy = 0.0;
  bool learn = true;
  nn::ScalarAdam adam;
};

}  // namespace ss
