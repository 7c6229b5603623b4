#include "apple/hqp/stack_io.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>

namespace apple::hqp {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& path, const std::string& what, const json* got = nullptr) {
  throw StackFormatError(path + ": " + what + (got != nullptr ? ", got " + got->dump() : ""));
}

const json& member(const json& object, const std::string& path, const char* key) {
  const auto it = object.find(key);
  if (it == object.end()) fail(path, std::string("missing \"") + key + "\"");
  return *it;
}

double number(const json& value, const std::string& path) {
  if (!value.is_number()) fail(path, "expected a number", &value);
  return value.get<double>();
}

/// lb / ub / eq: a number, "inf", "-inf", or missing (then `missing`).
double bound(const json& object, const std::string& path, const char* key, double missing) {
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return missing;
  if (it->is_number()) return it->get<double>();
  if (it->is_string()) {
    if (*it == "inf" || *it == "+inf") return kInf;
    if (*it == "-inf") return -kInf;
  }
  fail(path + "." + key, "expected a number, \"inf\" or \"-inf\"", &*it);
}

std::string optional_name(const json& object, const std::string& path) {
  const auto it = object.find("name");
  if (it == object.end()) return "";
  if (!it->is_string()) fail(path + ".name", "expected a string", &*it);
  return it->get<std::string>();
}

void read_bounds(const json& row, const std::string& path, double& lower, double& upper) {
  if (row.contains("eq")) {
    if (row.contains("lb") || row.contains("ub")) fail(path, "\"eq\" excludes \"lb\" and \"ub\"");
    lower = upper = bound(row, path, "eq", 0.0);
    if (!std::isfinite(lower)) fail(path + ".eq", "expected a finite number", &row["eq"]);
    return;
  }
  lower = bound(row, path, "lb", -kInf);
  upper = bound(row, path, "ub", kInf);
}

json bound_value(double v) {
  if (v == kInf) return "inf";
  if (v == -kInf) return "-inf";
  return v;
}

void write_bounds(json& row, double lower, double upper) {
  if (lower == upper) {
    row["eq"] = bound_value(lower);
    return;
  }
  if (lower != -kInf) row["lb"] = bound_value(lower);
  if (upper != kInf) row["ub"] = bound_value(upper);
}

}  // namespace

StackFile parse_stack_json(const std::string& text) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {  // malformed text, or a number out of double's range (1e400)
    throw StackFormatError(std::string("(document): not JSON: ") + e.what());
  }
  if (!root.is_object()) fail("(document)", "expected an object", &root);
  StackFile file;
  Stack& stack = file.stack;
  if (root.contains("format") && root["format"] != "apple.hqp.stack/1") {
    fail("format", "expected \"apple.hqp.stack/1\"", &root["format"]);
  }
  if (root.contains("variables")) {
    const json& variables = root["variables"];
    if (!variables.is_array()) fail("variables", "expected an array of names", &variables);
    for (std::size_t j = 0; j < variables.size(); ++j) {
      if (!variables[j].is_string()) fail("variables[" + std::to_string(j) + "]", "expected a string", &variables[j]);
      file.variable_names.push_back(variables[j].get<std::string>());
    }
    stack.n = static_cast<int>(variables.size());
    if (root.contains("n") && root["n"] != stack.n) fail("n", "expected the number of variables", &root["n"]);
  } else {
    const json& n = member(root, "(document)", "n");
    if (!n.is_number_integer() || n.get<std::int64_t>() < 0 || n.get<std::int64_t>() > kMaxStackVariables) {
      fail("n", "expected an integer in [0, " + std::to_string(kMaxStackVariables) + "]", &n);
    }
    stack.n = n.get<int>();
    file.variable_names.assign(static_cast<std::size_t>(stack.n), "");
  }
  if (root.contains("x_ref")) {
    const json& x_ref = root["x_ref"];
    if (!x_ref.is_array() || x_ref.size() != static_cast<std::size_t>(stack.n)) {
      fail("x_ref", "expected an array of " + std::to_string(stack.n) + " numbers", &x_ref);
    }
    stack.x_ref.resize(stack.n);
    for (int j = 0; j < stack.n; ++j) stack.x_ref[j] = number(x_ref[static_cast<std::size_t>(j)], "x_ref[" + std::to_string(j) + "]");
  }
  const json& levels = member(root, "(document)", "levels");
  if (!levels.is_array()) fail("levels", "expected an array", &levels);
  for (std::size_t p = 0; p < levels.size(); ++p) {
    const std::string level_path = "levels[" + std::to_string(p) + "]";
    const json& level_json = levels[p];
    if (!level_json.is_object()) fail(level_path, "expected an object", &level_json);
    Level level;
    std::vector<std::string> names;
    file.level_names.push_back(optional_name(level_json, level_path));
    if (level_json.contains("rows")) {
      const json& rows = level_json["rows"];
      if (!rows.is_array()) fail(level_path + ".rows", "expected an array", &rows);
      // Every row's size checked before A is allocated: a wrong n or a short row is an error, not an allocation.
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const std::string path = level_path + ".rows[" + std::to_string(i) + "]";
        if (!rows[i].is_object()) fail(path, "expected an object", &rows[i]);
        const json& a = member(rows[i], path, "a");
        if (!a.is_array() || a.size() != static_cast<std::size_t>(stack.n)) {
          fail(path + ".a", "expected an array of " + std::to_string(stack.n) + " numbers", &a);
        }
      }
      level.A.resize(static_cast<Eigen::Index>(rows.size()), stack.n);
      level.lb.resize(static_cast<Eigen::Index>(rows.size()));
      level.ub.resize(static_cast<Eigen::Index>(rows.size()));
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const std::string path = level_path + ".rows[" + std::to_string(i) + "]";
        const json& row = rows[i];
        const json& a = row["a"];
        const auto r = static_cast<Eigen::Index>(i);
        for (int j = 0; j < stack.n; ++j) {
          level.A(r, j) = number(a[static_cast<std::size_t>(j)], path + ".a[" + std::to_string(j) + "]");
        }
        read_bounds(row, path, level.lb[r], level.ub[r]);
        names.push_back(optional_name(row, path));
      }
    }
    if (level_json.contains("bounds")) {
      const json& bounds = level_json["bounds"];
      if (!bounds.is_array()) fail(level_path + ".bounds", "expected an array", &bounds);
      for (std::size_t i = 0; i < bounds.size(); ++i) {
        const std::string path = level_path + ".bounds[" + std::to_string(i) + "]";
        const json& row = bounds[i];
        if (!row.is_object()) fail(path, "expected an object", &row);
        const json& variable = member(row, path, "variable");
        int j = -1;
        if (variable.is_number_integer()) {
          j = variable.get<int>();
        } else if (variable.is_string()) {
          for (std::size_t v = 0; v < file.variable_names.size(); ++v) {
            if (file.variable_names[v] == variable.get<std::string>()) j = static_cast<int>(v);
          }
        }
        if (j < 0 || j >= stack.n) fail(path + ".variable", "expected a variable name or an index in [0, n)", &variable);
        double lower = 0.0;
        double upper = 0.0;
        read_bounds(row, path, lower, upper);
        level.add_bound(j, lower, upper);
        names.push_back(optional_name(row, path));
      }
    }
    stack.levels.push_back(std::move(level));
    file.row_names.push_back(std::move(names));
  }
  return file;
}

StackFile read_stack_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the stack file");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return parse_stack_json(text.str());
  } catch (const StackFormatError& e) {
    throw StackFormatError(path + ": " + e.what());
  }
}

std::string to_stack_json(const StackFile& file) {
  const Stack& stack = file.stack;
  json root;
  root["format"] = "apple.hqp.stack/1";
  const bool named = std::any_of(file.variable_names.begin(), file.variable_names.end(),
                                 [](const std::string& s) { return !s.empty(); });
  if (named) {
    root["variables"] = file.variable_names;
  } else {
    root["n"] = stack.n;
  }
  if (stack.x_ref.size() > 0) root["x_ref"] = std::vector<double>(stack.x_ref.data(), stack.x_ref.data() + stack.x_ref.size());
  json levels = json::array();
  for (std::size_t p = 0; p < stack.levels.size(); ++p) {
    const Level& level = stack.levels[p];
    auto name_of = [&](std::size_t i) -> std::string {
      return p < file.row_names.size() && i < file.row_names[p].size() ? file.row_names[p][i] : "";
    };
    json level_json = json::object();
    if (p < file.level_names.size() && !file.level_names[p].empty()) level_json["name"] = file.level_names[p];
    json rows = json::array();
    for (int i = 0; i < level.general_rows(); ++i) {
      json row;
      const std::string name = name_of(static_cast<std::size_t>(i));
      if (!name.empty()) row["name"] = name;
      row["a"] = std::vector<double>(level.A.cols());
      for (Eigen::Index j = 0; j < level.A.cols(); ++j) row["a"][static_cast<std::size_t>(j)] = level.A(i, j);
      write_bounds(row, level.lb[i], level.ub[i]);
      rows.push_back(row);
    }
    json bounds = json::array();
    for (int i = 0; i < level.bound_rows(); ++i) {
      json row;
      const std::string name = name_of(static_cast<std::size_t>(level.general_rows() + i));
      if (!name.empty()) row["name"] = name;
      const int j = level.bound_variable[i];
      if (named && j >= 0 && j < static_cast<int>(file.variable_names.size())) {
        row["variable"] = file.variable_names[static_cast<std::size_t>(j)];
      } else {
        row["variable"] = j;
      }
      write_bounds(row, level.bound_lb[i], level.bound_ub[i]);
      bounds.push_back(row);
    }
    if (!bounds.empty()) level_json["bounds"] = bounds;
    if (!rows.empty()) level_json["rows"] = rows;
    levels.push_back(level_json);
  }
  root["levels"] = levels;
  return root.dump(2) + "\n";
}

std::string to_stack_json(const Stack& stack) { return to_stack_json(StackFile{.stack = stack, .variable_names = {}, .level_names = {}, .row_names = {}}); }

void write_stack_file(const std::string& path, const StackFile& file) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write the stack file");
  out << to_stack_json(file);
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace apple::hqp
