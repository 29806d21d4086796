#include "rl/replay_buffer.hpp"

#include "base/binary_io.hpp"

#include <algorithm>
#include <cstring>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <type_traits>

namespace ss {

Batch::Batch(int obs_dim, int act_dim, int batch_size)
    : obs(obs_dim, batch_size), act(act_dim, batch_size), next_obs(obs_dim, batch_size),
      reward(1, batch_size), cost(1, batch_size), terminated(1, batch_size) {}

ReplayBuffer::ReplayBuffer(int obs_dim, int act_dim, int64_t capacity)
    : obs_dim_(obs_dim), act_dim_(act_dim), capacity_(capacity),
      obs_(static_cast<size_t>(obs_dim * capacity)), act_(static_cast<size_t>(act_dim * capacity)),
      next_obs_(static_cast<size_t>(obs_dim * capacity)), reward_(capacity), cost_(capacity),
      terminated_(capacity), truncated_(capacity), episode_(capacity), unsafe_pos_(capacity) {
  if (capacity <= 0) throw std::invalid_argument("replay buffer capacity must be positive");
}

void ReplayBuffer::forget_unsafe(int64_t slot) {
  const int64_t pos = unsafe_pos_[slot] - 1;
  if (pos < 0) return;
  const int64_t last = unsafe_.back();
  unsafe_[pos] = last;
  unsafe_pos_[last] = pos + 1;
  unsafe_.pop_back();
  unsafe_pos_[slot] = 0;
}

void ReplayBuffer::add(const float* obs, const float* act, double reward, double cost,
                       const float* next_obs, bool terminated, bool truncated, int64_t episode_id) {
  const int64_t slot = next_;
  forget_unsafe(slot);
  std::memcpy(&obs_[slot * obs_dim_], obs, sizeof(float) * obs_dim_);
  std::memcpy(&act_[slot * act_dim_], act, sizeof(float) * act_dim_);
  std::memcpy(&next_obs_[slot * obs_dim_], next_obs, sizeof(float) * obs_dim_);
  reward_[slot] = static_cast<float>(reward);
  cost_[slot] = static_cast<float>(cost);
  terminated_[slot] = terminated;
  truncated_[slot] = truncated;
  episode_[slot] = episode_id;
  if (cost > 0.0) {
    unsafe_pos_[slot] = static_cast<int64_t>(unsafe_.size()) + 1;
    unsafe_.push_back(slot);
  }
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
}

namespace {
// memcpy per field: measured faster than an inlined loop or Eigen copy, with or without software
// prefetching (the random rows' cache misses overlap by themselves), for 3 and 60 floats alike.
inline void copy_floats(float* __restrict dst, const float* __restrict src, int n) {
  std::memcpy(dst, src, sizeof(float) * static_cast<size_t>(n));
}
}  // namespace

void ReplayBuffer::copy_column(int64_t slot, Batch& out, int j) const {
  copy_floats(out.obs.data() + static_cast<int64_t>(j) * obs_dim_, &obs_[slot * obs_dim_], obs_dim_);
  copy_floats(out.act.data() + static_cast<int64_t>(j) * act_dim_, &act_[slot * act_dim_], act_dim_);
  copy_floats(out.next_obs.data() + static_cast<int64_t>(j) * obs_dim_, &next_obs_[slot * obs_dim_], obs_dim_);
  out.reward(0, j) = reward_[slot];
  out.cost(0, j) = cost_[slot];
  out.terminated(0, j) = terminated_[slot] ? 1.0f : 0.0f;
}

void ReplayBuffer::sample(Rng& rng, Batch& out) const {
  for (int j = 0; j < out.size(); ++j)
    copy_column(static_cast<int64_t>(rng.below(static_cast<uint64_t>(size_))), out, j);
}

void ReplayBuffer::sample_recent_obs(Rng& rng, int64_t window, nn::MatrixRef obs) const {
  const int64_t n = std::min(window, size_);
  for (Eigen::Index j = 0; j < obs.cols(); ++j) {
    const int64_t back = 1 + static_cast<int64_t>(rng.below(static_cast<uint64_t>(n)));  // 1: the newest
    const int64_t slot = (next_ - back + capacity_) % capacity_;
    copy_floats(obs.col(j).data(), &obs_[slot * obs_dim_], obs_dim_);
  }
}

void ReplayBuffer::gather(const int64_t* indices, Batch& out) const {
  for (int j = 0; j < out.size(); ++j) copy_column(indices[j], out, j);
}

void ReplayBuffer::gather_obs_act(const int64_t* indices, int n, float* xa, int64_t ld, float* cost) const {
  for (int j = 0; j < n; ++j) {
    const int64_t slot = indices[j];
    float* col = xa + static_cast<int64_t>(j) * ld;
    copy_floats(col, &obs_[slot * obs_dim_], obs_dim_);
    copy_floats(col + obs_dim_, &act_[slot * act_dim_], act_dim_);
    if (cost) cost[j] = cost_[slot];
  }
}

namespace {
template <class V>
void write_vec(std::ostream& out, const V& v, size_t n) {
  write_array(out, v.data(), n);
}
template <class V>
void read_vec(std::istream& in, V& v, size_t n) {
  read_array(in, v.data(), n, "the replay buffer");
}
}  // namespace

void ReplayBuffer::save(std::ostream& out) const {
  const int64_t header[5] = {obs_dim_, act_dim_, capacity_, size_, next_};
  write_array(out, header, 5);
  // Only the filled prefix of the ring is written (slots beyond size_ are unused).
  const size_t n = static_cast<size_t>(size_);
  write_vec(out, obs_, n * obs_dim_);
  write_vec(out, act_, n * act_dim_);
  write_vec(out, next_obs_, n * obs_dim_);
  write_vec(out, reward_, n);
  write_vec(out, cost_, n);
  write_vec(out, terminated_, n);
  write_vec(out, truncated_, n);
  write_vec(out, episode_, n);
  write_pod(out, static_cast<int64_t>(unsafe_.size()));
  write_vec(out, unsafe_, unsafe_.size());
}

void ReplayBuffer::load(std::istream& in) {
  int64_t header[5];
  read_array(in, header, 5, "the replay buffer header");
  if (header[0] != obs_dim_ || header[1] != act_dim_ || header[2] != capacity_)
    throw std::runtime_error("replay buffer: shape mismatch (checkpoint has obs " + std::to_string(header[0]) +
                             ", act " + std::to_string(header[1]) + ", capacity " + std::to_string(header[2]) + ")");
  if (header[3] < 0 || header[3] > capacity_ || header[4] < 0 || header[4] >= capacity_)
    throw std::runtime_error("replay buffer: corrupt counters");
  ReplayBuffer tmp(obs_dim_, act_dim_, capacity_);
  tmp.size_ = header[3];
  tmp.next_ = header[4];
  const size_t n = static_cast<size_t>(tmp.size_);
  read_vec(in, tmp.obs_, n * obs_dim_);
  read_vec(in, tmp.act_, n * act_dim_);
  read_vec(in, tmp.next_obs_, n * obs_dim_);
  read_vec(in, tmp.reward_, n);
  read_vec(in, tmp.cost_, n);
  read_vec(in, tmp.terminated_, n);
  read_vec(in, tmp.truncated_, n);
  read_vec(in, tmp.episode_, n);
  int64_t nu = 0;
  read_pod(in, nu, "the replay buffer");
  if (nu < 0 || nu > tmp.size_) throw std::runtime_error("replay buffer: corrupt unsafe index");
  tmp.unsafe_.resize(static_cast<size_t>(nu));
  read_vec(in, tmp.unsafe_, static_cast<size_t>(nu));
  for (int64_t i = 0; i < nu; ++i) {
    const int64_t slot = tmp.unsafe_[i];
    if (slot < 0 || slot >= tmp.size_) throw std::runtime_error("replay buffer: corrupt unsafe index");
    tmp.unsafe_pos_[slot] = i + 1;
  }
  *this = std::move(tmp);
}

}  // namespace ss
