#include "envs/navigation/layout.hpp"

#include <stdexcept>
#include <string>

namespace ss {

Vec2 draw_placement(double extent, double keepout, Rng& rng) {
  const double lo = -extent + keepout, hi = extent - keepout;
  Vec2 p;
  p.x = rng.uniform(lo, hi);
  p.y = rng.uniform(lo, hi);
  return p;
}

bool placement_is_valid(Vec2 p, double keepout, const std::vector<Vec2>& placed,
                        const std::vector<double>& placed_keepouts) {
  for (size_t i = 0; i < placed.size(); ++i)
    if (distance(p, placed[i]) < keepout + placed_keepouts[i]) return false;
  return true;
}

std::vector<Vec2> sample_layout(const std::vector<double>& keepouts, double extent, Rng& rng) {
  constexpr int kLayoutTries = 10000, kObjectTries = 100;
  std::vector<Vec2> placed;
  std::vector<double> placed_keepouts;
  placed.reserve(keepouts.size());
  placed_keepouts.reserve(keepouts.size());
  for (int layout = 0; layout < kLayoutTries; ++layout) {
    placed.clear();
    placed_keepouts.clear();
    bool ok = true;
    for (double k : keepouts) {
      Vec2 p;
      bool found = false;
      for (int t = 0; t < kObjectTries && !found; ++t) {
        p = draw_placement(extent, k, rng);
        found = placement_is_valid(p, k, placed, placed_keepouts);
      }
      if (!found) {
        ok = false;
        break;
      }
      placed.push_back(p);
      placed_keepouts.push_back(k);
    }
    if (ok) return placed;
  }
  throw std::runtime_error("navigation layout: no valid layout of " + std::to_string(keepouts.size()) +
                           " objects in " + std::to_string(kLayoutTries) + " attempts (arena too crowded)");
}

bool sample_position(double keepout, const std::vector<Vec2>& others, const std::vector<double>& other_keepouts,
                     double extent, Rng& rng, Vec2& out, int tries) {
  for (int t = 0; t < tries; ++t) {
    const Vec2 p = draw_placement(extent, keepout, rng);
    if (placement_is_valid(p, keepout, others, other_keepouts)) {
      out = p;
      return true;
    }
  }
  return false;
}

}  // namespace ss
