#include "smoothing_ipopt.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <exception>
#include <span>

namespace apple::nav::detail {
namespace {

using Ipopt::Index;
using Ipopt::Number;

std::string_view return_status_name(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return "solved";
    case Ipopt::Solved_To_Acceptable_Level: return "solved to an acceptable level";
    case Ipopt::Infeasible_Problem_Detected: return "infeasible problem detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "search direction became too small";
    case Ipopt::Diverging_Iterates: return "diverging iterates";
    case Ipopt::User_Requested_Stop: return "time budget spent";
    case Ipopt::Feasible_Point_Found: return "feasible point found";
    case Ipopt::Maximum_Iterations_Exceeded: return "maximum iterations exceeded";
    case Ipopt::Restoration_Failed: return "restoration failed";
    case Ipopt::Error_In_Step_Computation: return "error in step computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "maximum CPU time exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "not enough degrees of freedom";
    case Ipopt::Invalid_Problem_Definition: return "invalid problem definition";
    case Ipopt::Invalid_Option: return "invalid option";
    case Ipopt::Invalid_Number_Detected: return "invalid number detected";
    case Ipopt::Unrecoverable_Exception: return "unrecoverable exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "exception thrown in a callback";
    case Ipopt::Insufficient_Memory: return "insufficient memory";
    case Ipopt::Internal_Error: return "internal error";
  }
  return "unknown status";
}

// The TNLP view of a SmoothingProblem; keeps the last iterate.
class SmoothingNlp final : public Ipopt::TNLP {
 public:
  SmoothingNlp(const SmoothingProblem& problem, std::chrono::steady_clock::time_point deadline)
      : problem_(problem), deadline_(deadline), x_(static_cast<std::size_t>(problem.variable_count())) {}

  [[nodiscard]] const std::vector<double>& x() const { return x_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = problem_.variable_count();
    m = problem_.constraint_count();
    nnz_jac_g = problem_.jacobian_nonzeros();
    nnz_h_lag = problem_.hessian_nonzeros();
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    problem_.variable_bounds({x_l, static_cast<std::size_t>(n)}, {x_u, static_cast<std::size_t>(n)});
    problem_.constraint_bounds({g_l, static_cast<std::size_t>(m)}, {g_u, static_cast<std::size_t>(m)});
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda, Number*) override {
    if (init_z || init_lambda) return false;  // only the primal start is known
    if (init_x) problem_.initial_point({x, static_cast<std::size_t>(n)});
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& obj_value) override {
    obj_value = problem_.objective({x, static_cast<std::size_t>(n)});
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    problem_.objective_gradient({x, static_cast<std::size_t>(n)}, {grad_f, static_cast<std::size_t>(n)});
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    problem_.constraints({x, static_cast<std::size_t>(n)}, {g, static_cast<std::size_t>(m)});
    return true;
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index, Index nele_jac, Index* i_row, Index* j_col, Number* values) override {
    const auto count = static_cast<std::size_t>(nele_jac);
    if (values == nullptr) {
      problem_.jacobian_structure({i_row, count}, {j_col, count});
    } else {
      problem_.jacobian_values({x, static_cast<std::size_t>(n)}, {values, count});
    }
    return true;
  }
  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index m, const Number* lambda, bool, Index nele_hess, Index* i_row,
              Index* j_col, Number* values) override {
    const auto count = static_cast<std::size_t>(nele_hess);
    if (values == nullptr) {
      problem_.hessian_structure({i_row, count}, {j_col, count});
    } else {
      problem_.hessian_values({x, static_cast<std::size_t>(n)}, obj_factor, {lambda, static_cast<std::size_t>(m)}, {values, count});
    }
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index, Number, Number, Number, Number, Number, Number, Number, Number, Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    return std::chrono::steady_clock::now() < deadline_;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index, const Number*, const Number*,
                         Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    std::copy(x, x + n, x_.begin());
  }

 private:
  const SmoothingProblem& problem_;
  std::chrono::steady_clock::time_point deadline_;
  std::vector<double> x_;
};

}  // namespace

struct IpoptSmoothingSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
};

IpoptSmoothingSolver::IpoptSmoothingSolver(int max_iterations, double tolerance) : impl_(std::make_unique<Impl>()) {
  impl_->app = IpoptApplicationFactory();
  Ipopt::OptionsList& options = *impl_->app->Options();
  options.SetIntegerValue("print_level", 0);
  options.SetStringValue("sb", "yes");  // no banner
  options.SetIntegerValue("max_iter", max_iterations);
  // Optimality to 1e-6 is far below what changes a path; the constraints (the motion, the ends)
  // hold to `tolerance`.
  options.SetNumericValue("tol", 1e-6);
  options.SetNumericValue("constr_viol_tol", tolerance);
  options.SetStringValue("mu_strategy", "adaptive");
  options.SetStringValue("hessian_approximation", "exact");
  // An empty options file name: no ipopt.opt from the working folder changes what runs.
  impl_->app->Initialize("");
}

IpoptSmoothingSolver::~IpoptSmoothingSolver() = default;
IpoptSmoothingSolver::IpoptSmoothingSolver(IpoptSmoothingSolver&&) noexcept = default;
IpoptSmoothingSolver& IpoptSmoothingSolver::operator=(IpoptSmoothingSolver&&) noexcept = default;

SmoothingSolve IpoptSmoothingSolver::solve(const SmoothingProblem& problem, std::chrono::steady_clock::time_point deadline) {
  SmoothingSolve result;
  Ipopt::SmartPtr<SmoothingNlp> nlp = new SmoothingNlp(problem, deadline);
  Ipopt::ApplicationReturnStatus status = Ipopt::Internal_Error;
  try {
    status = impl_->app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(nlp)));
  } catch (const std::exception& e) {
    result.message = std::string("Ipopt threw: ") + e.what();
    return result;
  }
  result.message = return_status_name(status);
  result.x = nlp->x();
  if (Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = impl_->app->Statistics(); Ipopt::IsValid(stats)) result.iterations = stats->IterationCount();
  if (status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level) {
    result.outcome = SmoothingSolve::Outcome::kSolved;
  } else if (status == Ipopt::User_Requested_Stop || status == Ipopt::Maximum_Iterations_Exceeded || status == Ipopt::Maximum_CpuTime_Exceeded) {
    result.outcome = SmoothingSolve::Outcome::kBudgetSpent;
  }
  return result;
}

}  // namespace apple::nav::detail
