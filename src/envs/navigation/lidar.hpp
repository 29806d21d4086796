#pragma once
// Safety Gym's pseudo-lidar: each object lights the angular bin it lies in, in the robot's frame,
// with strength falling linearly to 0 at max_dist, and leaks into the two neighbouring bins in
// proportion to where it sits inside its bin (the "alias"), so the reading varies smoothly with angle.
namespace ss {

constexpr int kLidarBins = 16;

// The robot's planar pose: position and the world->body rotation of its body frame
// (MuJoCo's row-major xmat; only the in-plane 2x2 block is used, since the robot only yaws).
struct LidarPose {
  double x = 0.0, y = 0.0;
  const double* xmat = nullptr;
};

// Adds one object at world (ox, oy) to `bins` (num_bins values), keeping per-bin maxima.
// Callers zero `bins` first; several object types may share one set of bins.
void lidar_add(const LidarPose& robot, double ox, double oy, double max_dist, int num_bins, float* bins);

}  // namespace ss
