// A downstream program built against an installed apple (tests/install): forward kinematics of the
// installed arm, a two-level HQP stack, the installed default scenario and a pick-and-place skill.
// Usage: apple_consumer <prefix>/share/apple/models/apple/apple_iiwa14.urdf <prefix>/share/apple

#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>

#include "apple/hqp/solver.hpp"
#include "apple/hqp/stack.hpp"
#include "apple/robot/kinematics.hpp"
#include "apple/robot/model.hpp"
#include "apple/runtime/jobs.hpp"
#include "apple/sim/scenario.hpp"
#include "apple/skills/pick_place.hpp"

namespace {

int run(const std::filesystem::path& urdf, const std::filesystem::path& data) {
  using namespace apple;
  const robot::Model model = robot::Model::from_urdf_file(urdf);
  robot::KinematicsData kinematics(model);
  forward_kinematics(model, JointVector::Zero(model.dof()), kinematics);
  const Eigen::Vector3d tcp = kinematics.T_root_link[static_cast<std::size_t>(model.link_index("tcp"))].translation();
  std::printf("%s: %d joints, tcp at q = 0: (%.3f, %.3f, %.3f) m\n", model.name().c_str(), model.dof(), tcp.x(), tcp.y(),
              tcp.z());

  // Level 0: x0 + x1 = 1 and x1 <= 0.5; level 1: x0 = 2, reachable below it: x = (2, -1).
  hqp::Stack stack;
  stack.n = 2;
  stack.levels.resize(2);
  stack.levels[0].add_row(Eigen::RowVector2d(1.0, 1.0), 1.0, 1.0);
  stack.levels[0].add_bound(1, -hqp::kInf, 0.5);
  stack.levels[1].add_row(Eigen::RowVector2d(1.0, 0.0), 2.0, 2.0);
  hqp::HqpWorkspace workspace(2, 2, 2);
  const hqp::HqpResult& result = hqp::solve(stack, workspace);
  std::printf("hqp: %s, x = (%.3f, %.3f)\n", hqp::to_string(result.status), result.x[0], result.x[1]);
  if (result.status != hqp::HqpStatus::kSolved || std::abs(result.x[0] - 2.0) > 1e-9 || std::abs(result.x[1] + 1.0) > 1e-9) {
    return 1;
  }

  const sim::Scenario scenario = sim::load_scenario_file(data / "scenarios/default.yaml", data);
  runtime::JobRunner jobs(runtime::JobMode::kDeterministic);
  const skills::PickPlaceSkill skill(model, scenario.catalog, skills::PickPlaceConfig{}, jobs);
  std::printf("scenario '%s' (%zu goods, robot %s), skill %s\n", scenario.name.c_str(), scenario.goods.size(),
              scenario.urdf.string().c_str(), skill.name());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: apple_consumer URDF DATA_DIR\n");
    return 2;
  }
  try {
    return run(argv[1], argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apple_consumer: %s\n", e.what());
    return 1;
  }
}
