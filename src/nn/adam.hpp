#pragma once
// Adam with optional global gradient-norm clipping, over one network's contiguous parameters.
#include <cstdint>
#include <iosfwd>

#include "nn/mlp.hpp"

namespace ss::nn {

struct AdamConfig {
  float lr = 3e-4f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float eps = 1e-8f;
  float grad_clip_norm = 0.0f;  // 0 disables clipping
};

class Adam {
 public:
  Adam() = default;
  Adam(const MlpShape& shape, AdamConfig config);

  // One step (PyTorch semantics): if config.grad_clip_norm > 0 and the global norm exceeds it, grads are
  // scaled in place by grad_clip_norm / (norm + 1e-6) (torch.nn.utils.clip_grad_norm_); then
  //   m = b1 m + (1-b1) g,  v = b2 v + (1-b2) g^2,
  //   p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps).
  // Returns the global norm before clipping. Never allocates.
  float step(MlpParams& params, MlpParams& grads);
  // The same step with the global norm of `grads` already known (from grad_stats()): one pass over memory.
  float step(MlpParams& params, MlpParams& grads, float norm);

  AdamConfig config;
  int64_t t = 0;
  MlpParams m, v;
};

// Adam on a single scalar (log temperature, multipliers); same update and clipping (|grad|) in double.
struct ScalarAdam {
  AdamConfig config;
  int64_t t = 0;
  double m = 0.0, v = 0.0;
  void step(double& param, double grad);
};

// Binary save/load of the optimiser state (t, m, v; not the config, which comes from the experiment
// configuration). Format: 8-byte magic "SSNNADM1", int64 t, then m and v in the MlpParams format.
// load throws std::runtime_error on a bad magic, a truncated stream or a shape mismatch with a
// non-empty adam.m, leaving `adam` untouched.
void save(std::ostream& out, const Adam& adam);
void load(std::istream& in, Adam& adam);

}  // namespace ss::nn
