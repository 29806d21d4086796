#pragma once
// An agent that hands every call to a real one, for tests that watch what the trainer asks of an agent:
// a test overrides the calls it records and forwards the rest unchanged.
#include <iosfwd>

#include "rl/agent.hpp"

namespace ss::test {

class ForwardingAgent : public Agent {
 public:
  explicit ForwardingAgent(Agent& inner) : inner_(inner) {}
  void act(nn::ConstMatrixRef obs, nn::MatrixRef action, bool deterministic) override {
    inner_.act(obs, action, deterministic);
  }
  void update(const ReplayBuffer& replay) override { inner_.update(replay); }
  void on_episode_end(double episode_return, double episode_cost, bool mean_action) override {
    inner_.on_episode_end(episode_return, episode_cost, mean_action);
  }
  void write_metrics(MetricsRow& row, const ReplayBuffer& replay) override { inner_.write_metrics(row, replay); }
  void save(std::ostream& out) const override { inner_.save(out); }
  void load(std::istream& in) override { inner_.load(in); }
  void save_epoch_state(std::ostream& out) const override { inner_.save_epoch_state(out); }
  void load_epoch_state(std::istream& in) override { inner_.load_epoch_state(in); }

 private:
  Agent& inner_;
};

}  // namespace ss::test
