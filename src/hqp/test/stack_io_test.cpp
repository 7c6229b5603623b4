// Stack files: round trip, the documented examples, and errors that name the JSON path.

#include <gtest/gtest.h>

#include <string>

#include "apple/testing/example_stacks.hpp"
#include "apple/hqp/solver.hpp"
#include "apple/hqp/stack_io.hpp"

namespace apple::hqp {
namespace {

void expect_same(const Stack& a, const Stack& b) {
  ASSERT_EQ(a.n, b.n);
  ASSERT_EQ(a.levels.size(), b.levels.size());
  EXPECT_EQ(a.x_ref, b.x_ref);
  for (std::size_t p = 0; p < a.levels.size(); ++p) {
    EXPECT_EQ(a.levels[p].A, b.levels[p].A);
    EXPECT_EQ(a.levels[p].lb, b.levels[p].lb);
    EXPECT_EQ(a.levels[p].ub, b.levels[p].ub);
    EXPECT_EQ(a.levels[p].bound_variable, b.levels[p].bound_variable);
    EXPECT_EQ(a.levels[p].bound_lb, b.levels[p].bound_lb);
    EXPECT_EQ(a.levels[p].bound_ub, b.levels[p].bound_ub);
  }
}

TEST(StackIo, RoundTripIsExact) {
  for (Stack stack : {apple::testing::make_stack_a(), apple::testing::make_stack_b(), apple::testing::make_grasp_like_stack()}) {
    stack.x_ref = Eigen::VectorXd::LinSpaced(7, -0.1, 0.1);
    expect_same(parse_stack_json(to_stack_json(stack)).stack, stack);
  }
}

TEST(StackIo, NamesAndShorthands) {
  const StackFile file = parse_stack_json(R"({
    "variables": ["a", "b"],
    "levels": [
      {"name": "limits", "bounds": [{"variable": "b", "lb": "-inf", "ub": 1, "name": "b max"}],
       "rows": [{"a": [1, 1], "eq": 2, "name": "sum"}]},
      {"rows": [{"a": [1, 0], "lb": 0.5}]}]})");
  const Stack& s = file.stack;
  EXPECT_EQ(s.n, 2);
  EXPECT_EQ(file.level_names[0], "limits");
  EXPECT_EQ(file.row_names[0][0], "sum");
  EXPECT_EQ(file.row_names[0][1], "b max");
  EXPECT_EQ(s.levels[0].bound_variable[0], 1);
  EXPECT_EQ(s.levels[0].bound_lb[0], -kInf);
  EXPECT_EQ(s.levels[0].lb[0], 2.0);
  EXPECT_EQ(s.levels[0].ub[0], 2.0);
  EXPECT_EQ(s.levels[1].ub[0], kInf);
  const StackFile again = parse_stack_json(to_stack_json(file));
  EXPECT_EQ(again.variable_names, file.variable_names);
  EXPECT_EQ(again.row_names, file.row_names);
  expect_same(again.stack, s);
}

void expect_error(const std::string& text, const std::string& prefix) {
  try {
    (void)parse_stack_json(text);
    ADD_FAILURE() << "no error for " << text;
  } catch (const StackFormatError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0U) << e.what();
  }
}

TEST(StackIo, ErrorsNameTheJsonPath) {
  expect_error(R"({"n": 1, "levels": [{}, {}, {"rows": [{"a": [1], "lb": true}]}]})",
               "levels[2].rows[0].lb: expected a number");
  expect_error(R"({"n": 2, "levels": [{"rows": [{"a": [1]}]}]})", "levels[0].rows[0].a: expected an array of 2");
  expect_error(R"({"n": 2, "levels": [{"rows": [{"a": [1, "x"]}]}]})", "levels[0].rows[0].a[1]: expected a number");
  expect_error(R"({"n": 2, "levels": [{"bounds": [{"variable": "q", "lb": 0}]}]})",
               "levels[0].bounds[0].variable: expected a variable name");
  expect_error(R"({"levels": []})", "(document): missing \"n\"");
  expect_error(R"({"n": 1, "levels": [{"rows": [{"a": [1], "eq": 1, "lb": 0}]}]})", "levels[0].rows[0]: \"eq\" excludes");
  expect_error("{", "(document): not JSON");
  // A number beyond double's range is malformed input, not a crash of the JSON library.
  expect_error(R"({"n": 2, "levels": [{"rows": [{"a": [1e400, 1], "eq": 1}]}]})", "(document): not JSON");
}

TEST(StackIo, AbsurdSizesAreRefusedBeforeAllocating) {
  // 10^12 variables would need terabytes for one row: refused from the number alone.
  expect_error(R"({"n": 1000000000000, "levels": []})", "n: expected an integer in [0, 100000]");
  expect_error(R"({"n": 1e8, "levels": []})", "n: expected an integer");
  // A row shorter than n is found before the level's matrix is allocated.
  expect_error(R"({"n": 100000, "levels": [{"rows": [{"a": [1, 1], "eq": 1}, {"a": [1], "eq": 1}]}]})",
               "levels[0].rows[0].a: expected an array of 100000");
}

TEST(StackIo, ExampleFilesSolve) {
  HqpWorkspace workspace(7, 30, 6);
  for (const char* name : {"two_levels.json", "stack_b.json", "infeasible_grasp.json"}) {
    SCOPED_TRACE(name);
    const StackFile file = read_stack_file(std::string(APPLE_SOURCE_ROOT) + "/src/hqp/test/data/" + name);
    const HqpResult& result = solve(file.stack, workspace);
    EXPECT_EQ(result.status, HqpStatus::kSolved);
  }
}

TEST(StackIo, MissingFileIsBadInput) {
  EXPECT_THROW((void)read_stack_file("/nonexistent/stack.json"), std::invalid_argument);
}

}  // namespace
}  // namespace apple::hqp
