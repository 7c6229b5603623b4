#include "plan_ompl_baseline.hpp"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/Exception.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <cmath>
#include <memory>

namespace apple::bench {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

/// OMPL 1.5.2's planners hand the Reeds-Shepp motion validator states whose heading lies just
/// outside SO2's [-pi, pi] (from interpolation and sampling), which Debian's build (assertions on)
/// stops on; the validator here checks the motion between copies wrapped back into bounds.
class WrappingMotionValidator : public ob::ReedsSheppMotionValidator {
 public:
  using ob::ReedsSheppMotionValidator::ReedsSheppMotionValidator;
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const Wrapped w(si_, s1, s2);
    return ob::ReedsSheppMotionValidator::checkMotion(w.a, w.b);
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    const Wrapped w(si_, s1, s2);
    return ob::ReedsSheppMotionValidator::checkMotion(w.a, w.b, last_valid);
  }

 private:
  struct Wrapped {
    Wrapped(ob::SpaceInformation* si_in, const ob::State* s1, const ob::State* s2) : si(si_in), a(si->cloneState(s1)), b(si->cloneState(s2)) {
      si->enforceBounds(a);
      si->enforceBounds(b);
    }
    ~Wrapped() {
      si->freeState(a);
      si->freeState(b);
    }
    Wrapped(const Wrapped&) = delete;
    Wrapped& operator=(const Wrapped&) = delete;
    ob::SpaceInformation* si;
    ob::State* a;
    ob::State* b;
  };
};

ob::PlannerPtr make_planner(OmplPlanner planner, const ob::SpaceInformationPtr& si) {
  switch (planner) {
    case OmplPlanner::kBitStar: return std::make_shared<og::BITstar>(si);
    case OmplPlanner::kRrtStar: return std::make_shared<og::RRTstar>(si);
    case OmplPlanner::kInformedRrtStar: return std::make_shared<og::InformedRRTstar>(si);
  }
  return nullptr;
}

}  // namespace

const char* to_string(OmplPlanner planner) {
  switch (planner) {
    case OmplPlanner::kBitStar: return "ompl_bitstar";
    case OmplPlanner::kRrtStar: return "ompl_rrtstar";
    case OmplPlanner::kInformedRrtStar: return "ompl_informed_rrtstar";
  }
  return "unknown";
}

void seed_ompl(std::uint32_t seed) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed);
}

OmplResult plan_with_ompl(const nav::CollisionGrid& grid, const nav::Footprint& footprint, const OmplQuery& query, OmplPlanner planner) {
  auto space = std::make_shared<ob::ReedsSheppStateSpace>(query.turning_radius_m);
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, grid.origin_m.x());
  bounds.setLow(1, grid.origin_m.y());
  bounds.setHigh(0, grid.origin_m.x() + grid.width * grid.cell_m);
  bounds.setHigh(1, grid.origin_m.y() + grid.height * grid.cell_m);
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&grid, &footprint](const ob::State* state) {
    const auto* s = state->as<ob::SE2StateSpace::StateType>();
    return !nav::footprint_blocked(grid, footprint, {.x_m = s->getX(), .y_m = s->getY(), .theta_rad = s->getYaw()});
  });
  si->setMotionValidator(std::make_shared<WrappingMotionValidator>(si.get()));
  // OMPL's resolution is a fraction of the space's extent.
  si->setStateValidityCheckingResolution(query.check_spacing_m / space->getMaximumExtent());
  si->setup();

  ob::ScopedState<ob::SE2StateSpace> start(space);
  start->setXY(query.start.x_m, query.start.y_m);
  start->setYaw(wrap_angle(query.start.theta_rad));  // SO2 holds [-pi, pi)
  ob::ScopedState<ob::SE2StateSpace> goal(space);
  goal->setXY(query.goal.x_m, query.goal.y_m);
  goal->setYaw(wrap_angle(query.goal.theta_rad));
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(start, goal, 0.01);
  pdef->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
  const auto began = std::chrono::steady_clock::now();
  OmplResult result;
  pdef->setIntermediateSolutionCallback([&](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost) {
    if (!std::isfinite(result.first_solution_s)) {
      result.first_solution_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
    }
  });
  const ob::PlannerPtr p = make_planner(planner, si);
  ob::PlannerStatus status = ob::PlannerStatus::UNKNOWN;
  try {
    p->setProblemDefinition(pdef);
    p->setup();
    status = p->solve(ob::timedPlannerTerminationCondition(query.budget_s));
  } catch (const ompl::Exception&) {
    return result;  // an invalid start or goal: not solved (the bench draws only free ones)
  }
  result.solved = status == ob::PlannerStatus::EXACT_SOLUTION;
  if (result.solved) {
    if (!std::isfinite(result.first_solution_s)) result.first_solution_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
    result.length_m = pdef->getSolutionPath()->as<og::PathGeometric>()->length();
  }
  return result;
}

}  // namespace apple::bench
