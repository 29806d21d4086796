#include <algorithm>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "rl/replay_buffer.hpp"

using namespace ss;

namespace {
void add_numbered(ReplayBuffer& rb, int k, double cost, int64_t episode) {
  const float obs[2] = {static_cast<float>(k), -static_cast<float>(k)};
  const float act[1] = {0.5f * k};
  const float next[2] = {k + 1.0f, -(k + 1.0f)};
  rb.add(obs, act, k * 10.0, cost, next, k % 7 == 0, k % 5 == 0, episode);
}
}  // namespace

TEST(ReplayBuffer, StoresAndSamplesConsistentTransitions) {
  ReplayBuffer rb(2, 1, 100);
  for (int k = 0; k < 50; ++k) add_numbered(rb, k, 0.0, k / 10);
  EXPECT_EQ(rb.size(), 50);
  Rng rng(3);
  Batch b(2, 1, 64);
  rb.sample(rng, b);
  for (int j = 0; j < 64; ++j) {
    const float k = b.obs(0, j);
    EXPECT_GE(k, 0);
    EXPECT_LT(k, 50);
    EXPECT_EQ(b.obs(1, j), -k);
    EXPECT_EQ(b.act(0, j), 0.5f * k);
    EXPECT_EQ(b.next_obs(0, j), k + 1);
    EXPECT_EQ(b.reward(0, j), 10 * k);
    EXPECT_EQ(b.terminated(0, j), static_cast<int>(k) % 7 == 0 ? 1.0f : 0.0f);
  }
}

TEST(ReplayBuffer, RingOverwritesOldestAndTracksUnsafeSet) {
  ReplayBuffer rb(2, 1, 10);
  for (int k = 0; k < 10; ++k) add_numbered(rb, k, k % 3 == 0 ? 1.0 : 0.0, 0);  // unsafe: 0,3,6,9
  EXPECT_EQ(rb.num_unsafe(), 4);
  for (int k = 10; k < 14; ++k) add_numbered(rb, k, 0.0, 1);  // overwrites slots 0..3
  EXPECT_EQ(rb.size(), 10);
  EXPECT_EQ(rb.num_unsafe(), 2);  // 6 and 9 remain
  Rng rng(1);
  for (int t = 0; t < 100; ++t) {
    const int64_t s = rb.sample_unsafe_index(rng);
    EXPECT_GT(rb.cost_at(s), 0.0);
  }
}

TEST(ReplayBuffer, SaveLoadRoundTripAndMismatchRefused) {
  ReplayBuffer rb(2, 1, 20);
  for (int k = 0; k < 25; ++k) add_numbered(rb, k, k % 4 == 0 ? 1.0 : 0.0, k / 5);
  std::stringstream ss;
  rb.save(ss);
  ReplayBuffer copy(2, 1, 20);
  copy.load(ss);
  EXPECT_EQ(copy.size(), rb.size());
  EXPECT_EQ(copy.num_unsafe(), rb.num_unsafe());
  Rng r1(5), r2(5);
  Batch a(2, 1, 32), b(2, 1, 32);
  rb.sample(r1, a);
  copy.sample(r2, b);
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_EQ(a.cost, b.cost);

  std::stringstream again;
  rb.save(again);
  ReplayBuffer wrong(3, 1, 20);
  EXPECT_THROW(wrong.load(again), std::runtime_error);
  std::string bytes = ss.str();
  std::stringstream truncated(bytes.substr(0, bytes.size() / 2));
  ReplayBuffer victim(2, 1, 20);
  add_numbered(victim, 1, 0.0, 0);
  EXPECT_THROW(victim.load(truncated), std::runtime_error);
  EXPECT_EQ(victim.size(), 1);  // untouched
}

TEST(ReplayBuffer, RecentObservationsComeFromTheNewestWindowOnlyAcrossTheRing) {
  ReplayBuffer rb(2, 1, 10);
  Rng rng(5);
  nn::Matrix obs(2, 400);
  for (int k = 0; k < 6; ++k) add_numbered(rb, k, 0.0, 0);  // not yet wrapped: transitions 0..5
  rb.sample_recent_obs(rng, 4, obs);
  std::vector<int> seen(20, 0);
  for (Eigen::Index j = 0; j < obs.cols(); ++j) {
    const int k = static_cast<int>(obs(0, j));
    EXPECT_GE(k, 2);
    EXPECT_LE(k, 5);
    EXPECT_EQ(obs(1, j), -obs(0, j));
    ++seen[k];
  }
  for (int k = 2; k <= 5; ++k) EXPECT_GT(seen[k], 50) << "uniform over the window: " << k;

  for (int k = 6; k < 13; ++k) add_numbered(rb, k, 0.0, 1);  // wrapped: the ring holds 3..12, newest in slot 2
  std::fill(seen.begin(), seen.end(), 0);
  rb.sample_recent_obs(rng, 5, obs);
  for (Eigen::Index j = 0; j < obs.cols(); ++j) ++seen[static_cast<int>(obs(0, j))];
  for (int k = 0; k < 20; ++k) {
    if (k >= 8 && k <= 12) EXPECT_GT(seen[k], 40) << k;
    else EXPECT_EQ(seen[k], 0) << k;
  }

  rb.sample_recent_obs(rng, 1000, obs);  // a window larger than the buffer: all it holds
  for (Eigen::Index j = 0; j < obs.cols(); ++j) {
    EXPECT_GE(obs(0, j), 3);
    EXPECT_LE(obs(0, j), 12);
  }
}
