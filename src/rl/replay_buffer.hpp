#pragma once
// Fixed-capacity ring of transitions in contiguous column-major storage (one transition per column).
// Besides uniform sampling it keeps the index set of unsafe transitions (cost > 0), so that a safety
// classifier can draw class-balanced batches, and each transition's episode id, so that held-out
// evaluation can be split by episode rather than by shuffled transition.
#include <cstdint>
#include <cstdlib>
#include <iosfwd>
#include <new>
#include <utility>
#include <vector>

#include "base/rng.hpp"
#include "nn/tensor.hpp"
#include "rl/experience.hpp"

namespace ss {

// A sampled mini-batch, preallocated for a fixed batch size.
struct Batch {
  Batch() = default;
  Batch(int obs_dim, int act_dim, int batch_size);
  int size() const { return static_cast<int>(reward.cols()); }
  nn::Matrix obs, act, next_obs;           // D x B, A x B, D x B
  nn::Matrix reward, cost, terminated;     // 1 x B (terminated is 0/1)
};

// A fixed-size array of a trivial type, zero-initialised by calloc: a large capacity costs address space
// but no page is touched (faulted in, zeroed) before a transition is stored in it.
template <class T>
class ZeroedArray {
 public:
  ZeroedArray() = default;
  explicit ZeroedArray(size_t n) : n_(n), p_(n ? static_cast<T*>(std::calloc(n, sizeof(T))) : nullptr) {
    if (n && !p_) throw std::bad_alloc();
  }
  ZeroedArray(ZeroedArray&& o) noexcept : n_(std::exchange(o.n_, 0)), p_(std::exchange(o.p_, nullptr)) {}
  ZeroedArray& operator=(ZeroedArray&& o) noexcept {
    std::swap(n_, o.n_);
    std::swap(p_, o.p_);
    return *this;
  }
  ZeroedArray(const ZeroedArray&) = delete;
  ZeroedArray& operator=(const ZeroedArray&) = delete;
  ~ZeroedArray() { std::free(p_); }
  T* data() { return p_; }
  const T* data() const { return p_; }
  size_t size() const { return n_; }
  T& operator[](size_t i) { return p_[i]; }
  const T& operator[](size_t i) const { return p_[i]; }

 private:
  size_t n_ = 0;
  T* p_ = nullptr;
};

class ReplayBuffer final : public ExperienceStore {
 public:
  ReplayBuffer(int obs_dim, int act_dim, int64_t capacity);

  void add(const float* obs, const float* act, double reward, double cost, const float* next_obs,
           bool terminated, bool truncated, int64_t episode_id);

  int64_t size() const { return size_; }
  int64_t capacity() const override { return capacity_; }
  int obs_dim() const { return obs_dim_; }
  int act_dim() const { return act_dim_; }
  int64_t num_unsafe() const { return static_cast<int64_t>(unsafe_.size()); }

  // Uniform sample with replacement.
  void sample(Rng& rng, Batch& out) const;
  // Observations only, drawn uniformly with replacement from the `window` most recent transitions (all
  // of them when fewer are stored), as the columns of obs (obs_dim x n). Requires size() > 0.
  void sample_recent_obs(Rng& rng, int64_t window, nn::MatrixRef obs) const;
  // Copies the transitions at `indices` (slot numbers in [0, size())) into `out`.
  void gather(const int64_t* indices, Batch& out) const;
  // Only [obs; act] of the n transitions at `indices`, as the columns of xa ((obs_dim + act_dim) x n,
  // leading dimension ld), and their costs into cost[0..n) (if not null).
  void gather_obs_act(const int64_t* indices, int n, float* xa, int64_t ld, float* cost) const;
  // Slot of a uniformly drawn unsafe transition; requires num_unsafe() > 0.
  int64_t sample_unsafe_index(Rng& rng) const { return unsafe_[rng.below(unsafe_.size())]; }

  double cost_at(int64_t slot) const { return cost_[slot]; }
  int64_t episode_at(int64_t slot) const { return episode_[slot]; }

  void save(std::ostream& out) const override;
  void load(std::istream& in) override;  // throws on mismatch; leaves *this untouched on failure

 private:
  void forget_unsafe(int64_t slot);
  void copy_column(int64_t slot, Batch& out, int j) const;

  int obs_dim_, act_dim_;
  int64_t capacity_, size_ = 0, next_ = 0;
  ZeroedArray<float> obs_, act_, next_obs_, reward_, cost_;
  ZeroedArray<uint8_t> terminated_, truncated_;
  ZeroedArray<int64_t> episode_;
  std::vector<int64_t> unsafe_;       // slots with cost > 0
  ZeroedArray<int64_t> unsafe_pos_;   // slot -> 1 + position in unsafe_, or 0
};

}  // namespace ss
