#include "algos/twin_critic.hpp"

#include <istream>
#include <ostream>

#include "nn/parallel.hpp"

namespace ss {

TwinCritic::TwinCritic(int obs_dim, int act_dim, const CriticConfig& cfg, int batch, Pessimism pessimism, Rng& rng)
    : obs_dim_(obs_dim), act_dim_(act_dim), pessimism_(pessimism), ws_(std::make_shared<Workspaces>()),
      shape_(nn::MlpShape::of(obs_dim + act_dim, cfg.hidden, 1, cfg.activation)), batch_(batch) {
  const nn::MlpShape& shape = shape_;
  for (int k = 0; k < 2; ++k) {
    q_[k] = nn::MlpParams(shape);
    nn::init_default(q_[k], rng);
    target_[k] = nn::MlpParams(shape);
    nn::copy_params(target_[k], q_[k]);
    grad_[k] = nn::MlpParams(shape);
    adam_[k] = nn::Adam(shape, cfg.adam);
    ws_->net[k] = nn::MlpWorkspace(shape, batch);
    dout_[k].resize(1, batch);
    selected_[k].resize(batch);
    grad_sel_[k].resize(act_dim, batch);
  }
  ones_.setOnes(1, batch);
}

void TwinCritic::combine(const nn::Matrix& a, const nn::Matrix& b, nn::Matrix& out) const {
  if (pessimism_ == Pessimism::min)
    out = a.cwiseMin(b);
  else
    out = a.cwiseMax(b);
}

// The two critics of a twin never read each other's state until their results are combined, so each
// call below runs them as two items of nn::parallel_items: on two engine threads at the same time, with
// the same numbers as one after the other (each critic's arithmetic does not depend on the thread).

void TwinCritic::target_value(nn::ConstMatrixRef xa, nn::Matrix& out) {
  const nn::Matrix* t[2];
  nn::parallel_items(2, [&](int k) { t[k] = &nn::forward(target_[k], ws_->net[k], xa); });
  combine(*t[0], *t[1], out);
}

bool TwinCritic::update(nn::ConstMatrixRef xa, nn::ConstMatrixRef y) {
  const Eigen::Index B = y.cols();
  const float inv_b = 1.0f / static_cast<float>(B);
  const float two_inv_b = 2.0f * inv_b;
  double sq[2], sum[2];
  nn::GradStats stats[2];
  nn::parallel_items(2, [&](int k) {
    const nn::Matrix& q = nn::forward(q_[k], ws_->net[k], xa);
    // Loss mean_j (q_j - y_j)^2 and its gradient 2 (q_j - y_j) / B in one pass.
    double sq_k = 0.0, sum_k = 0.0;
    float* d = dout_[k].data();
    for (Eigen::Index j = 0; j < B; ++j) {
      const float r = q(0, j) - y(0, j);
      d[j] = r * two_inv_b;
      sq_k += static_cast<double>(r) * r;
      sum_k += q(0, j);
    }
    sq[k] = sq_k;
    sum[k] = sum_k;
    nn::backward(q_[k], ws_->net[k], dout_[k], &grad_[k], nullptr);
    stats[k] = nn::grad_stats(grad_[k]);
  });
  if (!stats[0].finite || !stats[1].finite) return false;
  nn::parallel_items(2, [&](int k) { adam_[k].step(q_[k], grad_[k], stats[k].norm); });
  double loss = 0.0, mean = 0.0;
  for (int k = 0; k < 2; ++k) {
    loss += sq[k] / static_cast<double>(B);
    mean += sum[k] / static_cast<double>(B) * 0.5;
  }
  last_loss_ = loss * 0.5;  // mean over the two critics
  last_mean_ = mean;
  epoch.loss.add(last_loss_);
  epoch.mean.add(last_mean_);
  return true;
}

void TwinCritic::value_and_action_grad(nn::ConstMatrixRef xa, nn::Matrix& value, nn::Matrix& grad_action) {
  const nn::Matrix* q[2];
  nn::parallel_items(2, [&](int k) { q[k] = &nn::forward(q_[k], ws_->net[k], xa); });
  const nn::Matrix& q1 = *q[0];
  const nn::Matrix& q2 = *q[1];
  combine(q1, q2, value);
  // The gradient of min/max flows only into the critic that was selected for each sample (d value/dQ = 1
  // there, 0 for the other critic): each critic backpropagates just its selected samples, and only to the
  // action rows of its input [x; a].
  const bool take_min = pessimism_ == Pessimism::min;
  int count[2] = {0, 0};
  for (int j = 0; j < q1.cols(); ++j) {
    const bool first = take_min ? q1(0, j) <= q2(0, j) : q1(0, j) >= q2(0, j);
    const int k = first ? 0 : 1;
    selected_[k][count[k]++] = j;
  }
  nn::parallel_items(2, [&](int k) {
    nn::backward_input(q_[k], ws_->net[k], ones_, selected_[k].data(), count[k], obs_dim_, grad_sel_[k].data(), act_dim_);
  });
  for (int k = 0; k < 2; ++k)
    for (int c = 0; c < count[k]; ++c) grad_action.col(selected_[k][c]) = grad_sel_[k].col(c);
}

bool TwinCritic::share_workspaces(const TwinCritic& other) {
  if (!(other.shape_ == shape_) || other.batch_ != batch_) return false;
  ws_ = other.ws_;
  return true;
}

void TwinCritic::update_targets(float tau) {
  nn::parallel_items(2, [&](int k) { nn::polyak_update(target_[k], q_[k], tau); });
}

void TwinCritic::save(std::ostream& out) const {
  for (int k = 0; k < 2; ++k) {
    nn::save(out, q_[k]);
    nn::save(out, target_[k]);
    nn::save(out, adam_[k]);
  }
}

void TwinCritic::load(std::istream& in) {
  for (int k = 0; k < 2; ++k) {
    nn::load(in, q_[k]);
    nn::load(in, target_[k]);
    nn::load(in, adam_[k]);
  }
}

}  // namespace ss
