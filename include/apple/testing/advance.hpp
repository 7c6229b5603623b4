#pragma once
// Advance: how a driver contract check lets time pass on the system under test.

#include <functional>

namespace apple::testing {

/// Lets `seconds` of the driver's time pass: World::step_for in simulation, a sleep on the robot.
using Advance = std::function<void(double seconds)>;

}  // namespace apple::testing
