// Random draws in a fixed order. The arguments of a call are evaluated in no specified
// order (GCC: right to left on x86-64, left to right on aarch64), so a test that writes
// f(unit(rng), unit(rng)) draws other values on an ARM robot computer than on a PC, and
// sees other frames. These helpers draw one value per statement, the last component first
// (the order the x86-64 builds the tests were written with happened to use), on every
// machine.
#pragma once

#include <Eigen/Core>

namespace zenith::test {

template <typename Distribution, typename Rng>
Eigen::Vector2d DrawVector2(Distribution& distribution, Rng& rng) {
  const double y = distribution(rng);
  const double x = distribution(rng);
  return {x, y};
}

}  // namespace zenith::test
