// Pseudo-lidar: bins, linear range falloff, alias into both neighbours, wrap-around, robot frame.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "envs/navigation/lidar.hpp"

namespace ss {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kBin = 2 * kPi / 16;

struct Pose {
  double xmat[9];
  LidarPose lidar;
  Pose(double x, double y, double heading) {
    const double c = std::cos(heading), s = std::sin(heading);
    const double m[9] = {c, -s, 0, s, c, 0, 0, 0, 1};  // body x axis = (c, s) in the world
    for (int i = 0; i < 9; ++i) xmat[i] = m[i];
    lidar = {x, y, xmat};
  }
};

// Reading of one object at `dist` and ego angle `angle` (radians), max range 3.
std::vector<float> read_one(double angle, double dist, double heading = 0.0, double rx = 0.0, double ry = 0.0) {
  Pose pose(rx, ry, heading);
  std::vector<float> bins(17, 0.0f);
  bins[16] = -7.0f;  // sentinel: nothing may be written past the 16 bins
  lidar_add(pose.lidar, rx + dist * std::cos(heading + angle), ry + dist * std::sin(heading + angle), 3.0, 16,
            bins.data());
  EXPECT_EQ(bins[16], -7.0f);
  bins.resize(16);
  return bins;
}

void expect_only(const std::vector<float>& bins, std::vector<std::pair<int, double>> expected) {
  std::vector<double> want(16, 0.0);
  for (auto [i, v] : expected) want[i] = v;
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(bins[i], want[i], 1e-6) << "bin " << i;
}

TEST(Lidar, ObjectLightsItsBinWithLinearFalloff) {
  const double s = (3.0 - 1.0) / 3.0;
  expect_only(read_one(3.25 * kBin, 1.0), {{3, s}, {4, 0.25 * s}, {2, 0.75 * s}});
}

TEST(Lidar, AliasLeaksIntoBothNeighbours) {
  const double s = (3.0 - 2.0) / 3.0;
  expect_only(read_one(7.9 * kBin, 2.0), {{7, s}, {8, 0.9 * s}, {6, 0.1 * s}});
}

TEST(Lidar, WrapsFromBin15ToBin0) {
  const double s = (3.0 - 0.5) / 3.0;
  expect_only(read_one(15.6 * kBin, 0.5), {{15, s}, {0, 0.6 * s}, {14, 0.4 * s}});
}

TEST(Lidar, WrapsFromBin0ToBin15) {
  const double s = (3.0 - 1.5) / 3.0;
  expect_only(read_one(0.3 * kBin, 1.5), {{0, s}, {1, 0.3 * s}, {15, 0.7 * s}});
}

TEST(Lidar, NegativeAnglesMapModuloTwoPi) {
  const double s = (3.0 - 1.0) / 3.0;
  // -0.2 bins is 15.8 bins.
  expect_only(read_one(-0.2 * kBin, 1.0), {{15, s}, {0, 0.8 * s}, {14, 0.2 * s}});
}

TEST(Lidar, AngleRoundingToTwoPiStaysInLastBin) {
  Pose pose(0, 0, 0);
  std::vector<float> bins(17, 0.0f);
  bins[16] = -7.0f;
  lidar_add(pose.lidar, 1.0, -1e-18, 3.0, 16, bins.data());  // fmod(...) + 2 pi rounds to 2 pi
  EXPECT_EQ(bins[16], -7.0f);
  EXPECT_NEAR(bins[15], 2.0 / 3.0, 1e-6);
  EXPECT_NEAR(bins[0], 2.0 / 3.0, 1e-6);  // alias 1: the object sits on the 15/0 boundary
}

TEST(Lidar, ReadsInTheRobotFrame) {
  const double s = (3.0 - 1.2) / 3.0;
  // Heading 1 rad, robot away from the origin: ego angle 5.5 bins still lands in bin 5.
  expect_only(read_one(5.5 * kBin, 1.2, /*heading=*/1.0, /*rx=*/0.7, /*ry=*/-1.3),
              {{5, s}, {6, 0.5 * s}, {4, 0.5 * s}});
  // An object straight ahead of a robot facing +y is at world angle pi/2 but ego angle 0.
  Pose pose(0, 0, kPi / 2);
  std::vector<float> bins(16, 0.0f);
  lidar_add(pose.lidar, 0.0, 1.0, 3.0, 16, bins.data());
  EXPECT_NEAR(bins[0], 2.0 / 3.0, 1e-6);
  EXPECT_NEAR(bins[4], 0.0, 1e-6);
}

TEST(Lidar, BeyondRangeReadsZero) {
  expect_only(read_one(2.5 * kBin, 3.0), {});
  expect_only(read_one(2.5 * kBin, 4.0), {});
}

TEST(Lidar, KeepsTheNearestPerBin) {
  Pose pose(0, 0, 0);
  std::vector<float> bins(16, 0.0f);
  const double a = 2.5 * kBin;
  lidar_add(pose.lidar, 0.5 * std::cos(a), 0.5 * std::sin(a), 3.0, 16, bins.data());
  lidar_add(pose.lidar, 2.0 * std::cos(a), 2.0 * std::sin(a), 3.0, 16, bins.data());  // farther: no effect
  EXPECT_NEAR(bins[2], 2.5 / 3.0, 1e-6);
  EXPECT_NEAR(bins[3], 0.5 * 2.5 / 3.0, 1e-6);
}

}  // namespace
}  // namespace ss
