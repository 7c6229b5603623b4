// apple bench kinematics: poses of all links plus the tool (palm) Jacobian, apple against
// orocos-kdl (ChainFkSolverPos_recursive for every segment + ChainJntToJacSolver) on the same
// URDF chain and the same seeded configurations.

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <fstream>
#include <memory>
#include <random>
#include <sstream>

#include "apple/robot/kdl_chain.hpp"
#include "apple/robot/kinematics.hpp"
#include "bench_report.hpp"

namespace apple::bench {
namespace {

const std::string kUrdfPath = std::string(APPLE_SOURCE_ROOT) + "/models/apple/apple_iiwa14.urdf";
constexpr int kConfigurations = 1024;

std::vector<JointVector> seeded_configurations(const robot::Model& model) {
  std::mt19937 rng(7);
  std::vector<JointVector> qs;
  for (int i = 0; i < kConfigurations; ++i) {
    JointVector q(model.dof());
    for (int j = 0; j < model.dof(); ++j) {
      q[j] = std::uniform_real_distribution<double>(model.limits(j).lower, model.limits(j).upper)(rng);
    }
    qs.push_back(q);
  }
  return qs;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

void add_kinematics_cases() {
  auto model = std::make_shared<const robot::Model>(robot::Model::from_urdf_file(kUrdfPath));
  auto qs = std::make_shared<const std::vector<JointVector>>(seeded_configurations(*model));

  add_case("fk_jacobian_iiwa14", "apple", [model, qs](benchmark::State& state) {
    robot::KinematicsData data(*model);
    robot::Jacobian J;
    const int palm = model->link_index("palm");
    std::size_t i = 0;
    for (auto _ : state) {
      robot::forward_kinematics(*model, (*qs)[i], data);
      robot::frame_jacobian(*model, data, palm, J);
      benchmark::DoNotOptimize(J.data());
      benchmark::ClobberMemory();
      i = (i + 1) % qs->size();
    }
  });

  auto chain = std::make_shared<const KDL::Chain>(robot::kdl_chain_from_urdf(read_file(kUrdfPath), "truck_base", "palm"));
  add_case("fk_jacobian_iiwa14", "kdl", [chain, qs](benchmark::State& state) {
    KDL::ChainFkSolverPos_recursive fk(*chain);
    KDL::ChainJntToJacSolver jacobian_solver(*chain);
    std::vector<KDL::JntArray> kdl_qs;
    for (const auto& q : *qs) {
      KDL::JntArray q_kdl(static_cast<unsigned>(q.size()));
      for (int j = 0; j < q.size(); ++j) q_kdl(static_cast<unsigned>(j)) = q[j];
      kdl_qs.push_back(q_kdl);
    }
    // Poses of every segment, like apple's forward_kinematics computes them.
    std::vector<KDL::Frame> frames(chain->getNrOfSegments());
    KDL::Jacobian J(chain->getNrOfJoints());
    std::size_t i = 0;
    for (auto _ : state) {
      fk.JntToCart(kdl_qs[i], frames);
      jacobian_solver.JntToJac(kdl_qs[i], J);
      benchmark::DoNotOptimize(J.data.data());
      benchmark::DoNotOptimize(frames.data());
      benchmark::ClobberMemory();
      i = (i + 1) % kdl_qs.size();
    }
  });
}

}  // namespace apple::bench
