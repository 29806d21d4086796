#include "envs/navigation/lidar.hpp"

#include <algorithm>
#include <cmath>

namespace ss {

void lidar_add(const LidarPose& robot, double ox, double oy, double max_dist, int num_bins, float* bins) {
  constexpr double kTwoPi = 6.283185307179586;
  const double dx = ox - robot.x, dy = oy - robot.y;
  const double* R = robot.xmat;
  // v = R^T (p_obj - p_robot): body-frame coordinates.
  const double ex = R[0] * dx + R[3] * dy;
  const double ey = R[1] * dx + R[4] * dy;
  const double dist = std::hypot(ex, ey);
  double angle = std::fmod(std::atan2(ey, ex), kTwoPi);
  if (angle < 0) angle += kTwoPi;
  const double bin_size = kTwoPi / num_bins;
  // A tiny negative angle wraps to exactly 2 pi in floating point: that belongs to the last bin.
  const int bin = std::min(static_cast<int>(angle / bin_size), num_bins - 1);
  const double s = std::max(0.0, max_dist - dist) / max_dist;
  bins[bin] = std::max(bins[bin], static_cast<float>(s));
  const double alias = std::clamp((angle - bin * bin_size) / bin_size, 0.0, 1.0);
  const int plus = (bin + 1) % num_bins, minus = (bin + num_bins - 1) % num_bins;
  bins[plus] = std::max(bins[plus], static_cast<float>(alias * s));
  bins[minus] = std::max(bins[minus], static_cast<float>((1.0 - alias) * s));
}

}  // namespace ss
