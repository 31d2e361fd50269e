// Trajectories: constant speed, heading along travel, the loop closes, lawnmower covers.
#include "zenith/sim/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "zenith/geometry/pose.hpp"
#include "zenith/io/error.hpp"

namespace zenith::sim {
namespace {

void ExpectConstantSpeedAndTangentHeading(const std::vector<TrajectoryPose>& poses, double step_m) {
  ASSERT_GT(poses.size(), 10u);
  for (std::size_t i = 1; i < poses.size(); ++i) {
    const double dx = poses[i].x_m - poses[i - 1].x_m, dy = poses[i].y_m - poses[i - 1].y_m;
    // Chords on the arcs are a little shorter than the arc length.
    EXPECT_NEAR(std::hypot(dx, dy), step_m, 0.02 * step_m) << i;
    EXPECT_LT(std::abs(WrapAngle(std::atan2(dy, dx) - poses[i].yaw_rad)), 0.2) << i;
  }
}

TEST(Trajectory, LoopHasConstantSpeedAndCloses) {
  LoopOptions o;
  o.speed_mps = 0.6;
  o.frame_rate_hz = 30;
  const auto poses = LoopTrajectory(o);
  ExpectConstantSpeedAndTangentHeading(poses, 0.02);
  const double perimeter = 2 * (4.0 - 1.0) + 2 * (2.0 - 1.0) + 2 * M_PI * 0.5;
  EXPECT_NEAR(poses.size() * 0.02, perimeter, 0.03);
  EXPECT_NEAR(poses.back().time_s, (poses.size() - 1) / 30.0, 1e-12);
  EXPECT_NEAR(
      std::hypot(poses.back().x_m - poses.front().x_m, poses.back().y_m - poses.front().y_m), 0.0,
      0.03);
}

TEST(Trajectory, LawnmowerCoversEveryLane) {
  LawnmowerOptions o;
  o.x1_m = 10;
  o.y1_m = 4;
  const auto poses = LawnmowerTrajectory(o);
  ExpectConstantSpeedAndTangentHeading(poses, 0.1);
  for (int lane = 0; lane <= 4; ++lane) {
    int on_lane = 0;
    for (const auto& p : poses) on_lane += std::abs(p.y_m - lane) < 1e-9;
    EXPECT_GT(on_lane, 90) << lane;  // 10 m at 0.1 m per frame
  }
}

}  // namespace
}  // namespace zenith::sim

TEST(WaypointTrajectory, DwellsAtEachWaypointAndParsesItsText) {
  const auto waypoints = zenith::sim::ParseWaypoints("0.5 1 90; 2 -1 -45;");
  ASSERT_EQ(waypoints.size(), 2u);
  EXPECT_DOUBLE_EQ(waypoints[1].x_m, 2.0);
  EXPECT_NEAR(waypoints[0].yaw_rad, M_PI / 2, 1e-12);
  const auto poses = zenith::sim::WaypointTrajectory(waypoints, 0.5, 30.0);
  ASSERT_EQ(poses.size(), 30u);  // 15 frames at each
  EXPECT_DOUBLE_EQ(poses[14].x_m, 0.5);
  EXPECT_DOUBLE_EQ(poses[15].x_m, 2.0);
  EXPECT_NEAR(poses[29].time_s, 29.0 / 30.0, 1e-12);
  EXPECT_THROW(zenith::sim::ParseWaypoints("1 2"), zenith::InputError);
  EXPECT_THROW(zenith::sim::ParseWaypoints("1 2 3 4"), zenith::InputError);
  EXPECT_THROW(zenith::sim::ParseWaypoints(" ; "), zenith::InputError);
  EXPECT_THROW(zenith::sim::WaypointTrajectory(waypoints, 0.01, 30.0), zenith::InputError);
}
