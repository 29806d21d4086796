// nn::parallel_items: every item runs exactly once for any thread count, an item may not start another
// parallel region (products inside it stay on its thread), and the engine's products inside an item give
// the same bits as outside.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "nn/gemm.hpp"
#include "nn/parallel.hpp"

namespace {

using namespace ss::nn;
using Eigen::Index;

struct ThreadReset {
  ~ThreadReset() { set_num_threads(1); }
};

TEST(ParallelItems, EveryItemRunsOnceForAnyThreadCount) {
  ThreadReset reset;
  for (int threads : {1, 2, 3}) {
    set_num_threads(threads);
    for (int items : {0, 1, 2, 5}) {
      std::vector<std::atomic<int>> runs(static_cast<size_t>(items));
      parallel_items(items, [&](int i) { runs[static_cast<size_t>(i)].fetch_add(1); });
      for (int i = 0; i < items; ++i)
        EXPECT_EQ(runs[static_cast<size_t>(i)].load(), 1) << "item " << i << " of " << items << ", " << threads << " threads";
    }
  }
}

TEST(ParallelItems, AnItemIsInsideARegionAndNestedItemsStayOnItsThread) {
  ThreadReset reset;
  set_num_threads(2);
  EXPECT_FALSE(detail::inside_parallel_region());
  std::atomic<int> inside{0}, nested_elsewhere{0}, nested_runs{0};
  parallel_items(2, [&](int) {
    if (detail::inside_parallel_region()) inside.fetch_add(1);
    const std::thread::id me = std::this_thread::get_id();
    parallel_items(3, [&](int) {
      nested_runs.fetch_add(1);
      if (std::this_thread::get_id() != me) nested_elsewhere.fetch_add(1);
    });
  });
  EXPECT_EQ(inside.load(), 2);
  EXPECT_EQ(nested_runs.load(), 6);
  EXPECT_EQ(nested_elsewhere.load(), 0);
  EXPECT_FALSE(detail::inside_parallel_region());
}

// A product large enough to be split by rows (256^3 MACs) computed in two items at once equals the
// same product computed alone on one thread.
TEST(ParallelItems, ProductsInsideItemsGiveTheSameBits) {
  ThreadReset reset;
  const Index n = 256;
  std::vector<float> a(n * n), b(n * n);
  for (Index i = 0; i < n * n; ++i) {
    a[static_cast<size_t>(i)] = static_cast<float>((i * 7919) % 1000) * 1e-3f - 0.5f;
    b[static_cast<size_t>(i)] = static_cast<float>((i * 104729) % 997) * 1e-3f - 0.5f;
  }
  set_num_threads(1);
  std::vector<float> alone(n * n);
  GemmScratch scratch[2];
  gemm(false, false, n, n, n, 1.0f, a.data(), n, b.data(), n, 0.0f, alone.data(), n, scratch[0]);
  set_num_threads(2);
  std::vector<float> c[2] = {std::vector<float>(n * n), std::vector<float>(n * n)};
  parallel_items(2, [&](int k) {
    gemm(false, false, n, n, n, 1.0f, a.data(), n, b.data(), n, 0.0f, c[k].data(), n, scratch[k]);
  });
  EXPECT_TRUE(c[0] == alone);
  EXPECT_TRUE(c[1] == alone);
}

}  // namespace
