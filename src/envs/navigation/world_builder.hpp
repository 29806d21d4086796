#pragma once
// MJCF of a navigation world: the point robot (identical in both references), the goal, and the
// obstacles of one instance. Positions in the document are placeholders: the environment moves
// everything at reset by writing body positions, joint positions and mocap positions, so the model
// is compiled once per environment instance.
//
// Names: bodies "robot", "goal", "hazard<i>", "vase<i>", "pillar<i>", "gremlin<i>" (free) with
// "gremlin<i>mocap" and an equality weld of the same name; geoms carry their body's name (the robot
// has geoms "robot" and "pointarrow"); the robot's joints are "x", "y", "z", site "robot", sensors
// "accelerometer", "velocimeter", "gyro", "magnetometer"; cameras "overhead" (fixed, top-down).
#include <string>

#include "envs/navigation/nav_params.hpp"

namespace ss {

std::string navigation_mjcf(const NavParams& params, const ObstacleCounts& counts);

}  // namespace ss
