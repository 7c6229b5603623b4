#include "apple/nav/lattice_io.hpp"

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "apple/core/atomic_file.hpp"

namespace apple::nav {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "apple.lattice";
// Sizes beyond these are not a lattice: refused before anything is allocated for them.
constexpr std::size_t kMaxPrimitives = 100000;
constexpr std::size_t kMaxSamples = 100000;
constexpr double kEndTolerance_m = 1e-6;

/// Reads one JSON document's fields, naming the file and the field's path in every error.
class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw LatticeFileError(fmt::format("{}: {}: {}", name_, path, what));
  }

  const json& member(const json& object, const std::string& path, const char* key) const {
    if (!object.is_object()) fail(path, fmt::format("expected an object, got {}", object.type_name()));
    const auto it = object.find(key);
    if (it == object.end()) fail(path, fmt::format("missing \"{}\"", key));
    return *it;
  }

  double number(const json& object, const std::string& path, const char* key) const {
    const json& v = member(object, path, key);
    if (!v.is_number()) fail(path + "." + key, fmt::format("expected a number, got {}", v.dump()));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(path + "." + key, "expected a finite number");
    return d;
  }

  int integer(const json& object, const std::string& path, const char* key) const {
    const json& v = member(object, path, key);
    if (!v.is_number_integer()) fail(path + "." + key, fmt::format("expected an integer, got {}", v.dump()));
    const auto i = v.get<std::int64_t>();
    if (i < -1000000 || i > 1000000) fail(path + "." + key, fmt::format("{} is out of range", i));
    return static_cast<int>(i);
  }

  bool boolean(const json& object, const std::string& path, const char* key) const {
    const json& v = member(object, path, key);
    if (!v.is_boolean()) fail(path + "." + key, fmt::format("expected true or false, got {}", v.dump()));
    return v.get<bool>();
  }

  const json& array(const json& object, const std::string& path, const char* key, std::size_t max_size) const {
    const json& v = member(object, path, key);
    if (!v.is_array()) fail(path + "." + key, fmt::format("expected an array, got {}", v.type_name()));
    if (v.size() > max_size) fail(path + "." + key, fmt::format("{} entries, more than the {} allowed", v.size(), max_size));
    return v;
  }

  /// A fixed-length array of finite numbers.
  std::vector<double> numbers(const json& v, const std::string& path, std::size_t size) const {
    if (!v.is_array() || v.size() != size) fail(path, fmt::format("expected an array of {} numbers, got {}", size, v.dump()));
    std::vector<double> out;
    for (const json& e : v) {
      if (!e.is_number() || !std::isfinite(e.get<double>())) fail(path, fmt::format("expected finite numbers, got {}", v.dump()));
      out.push_back(e.get<double>());
    }
    return out;
  }

 private:
  std::string name_;
};

LatticeConfig read_config(const Reader& r, const json& c) {
  const std::string p = "config";
  LatticeConfig config{.resolution_m = r.number(c, p, "resolution_m"),
                       .headings = r.integer(c, p, "headings"),
                       .collision_cells_per_lattice_cell = r.integer(c, p, "collision_cells_per_lattice_cell"),
                       .design_speed_m_s = r.number(c, p, "design_speed_m_s"),
                       .max_steering_rad = r.number(c, p, "max_steering_rad"),
                       .max_turn_chord_m = r.number(c, p, "max_turn_chord_m"),
                       .max_heading_change = r.integer(c, p, "max_heading_change"),
                       .straight_steps = {},
                       .lane_changes = r.boolean(c, p, "lane_changes"),
                       .reverse = r.boolean(c, p, "reverse"),
                       .reverse_cost_factor = r.number(c, p, "reverse_cost_factor"),
                       .turn_cost_m_per_rad = r.number(c, p, "turn_cost_m_per_rad"),
                       .sample_spacing_m = r.number(c, p, "sample_spacing_m")};
  const json& steps = r.array(c, p, "straight_steps", 100);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (!steps[i].is_number_integer()) r.fail(fmt::format("config.straight_steps[{}]", i), "expected an integer");
    config.straight_steps.push_back(steps[i].get<int>());
  }
  if (config.headings != 8 && config.headings != 16) r.fail("config.headings", fmt::format("{} is not 8 or 16", config.headings));
  if (!(config.resolution_m > 0.0)) r.fail("config.resolution_m", fmt::format("{} is not > 0", config.resolution_m));
  if (config.collision_cells_per_lattice_cell < 1 || config.collision_cells_per_lattice_cell > 8) {
    r.fail("config.collision_cells_per_lattice_cell", fmt::format("{} is not in [1, 8]", config.collision_cells_per_lattice_cell));
  }
  return config;
}

MotionPrimitive read_primitive(const Reader& r, const json& j, const std::string& p, const PrimitiveSet& set) {
  const int headings = set.config.headings;
  MotionPrimitive m{.start_heading = r.integer(j, p, "start_heading"),
                    .end_heading = r.integer(j, p, "end_heading"),
                    .dx = r.integer(j, p, "dx"),
                    .dy = r.integer(j, p, "dy"),
                    .reverse = r.boolean(j, p, "reverse"),
                    .length_m = r.number(j, p, "length_m"),
                    .cost = r.number(j, p, "cost"),
                    .max_speed_m_s = r.number(j, p, "max_speed_m_s"),
                    .max_abs_steering_rad = r.number(j, p, "max_abs_steering_rad")};
  for (const auto& [field, value] : {std::pair{"start_heading", m.start_heading}, std::pair{"end_heading", m.end_heading}}) {
    if (value < 0 || value >= headings) r.fail(p + "." + field, fmt::format("{} is not a heading of {}", value, headings));
  }
  if (!(m.length_m > 0.0) || !(m.cost >= m.length_m) || !(m.max_speed_m_s > 0.0)) {
    r.fail(p, fmt::format("length {} m, cost {} and top speed {} m/s: expected length > 0, cost >= length, speed > 0", m.length_m,
                          m.cost, m.max_speed_m_s));
  }
  const json& samples = r.array(j, p, "samples", kMaxSamples);
  if (samples.size() < 2) r.fail(p + ".samples", "fewer than two samples");
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const std::vector<double> v = r.numbers(samples[i], fmt::format("{}.samples[{}]", p, i), 5);
    m.samples.push_back({.s_m = v[0], .x_m = v[1], .y_m = v[2], .theta_rad = v[3], .steering_rad = v[4]});
  }
  const double res = set.config.resolution_m;
  const PrimitiveSample& first = m.samples.front();
  const PrimitiveSample& last = m.samples.back();
  if (std::hypot(first.x_m, first.y_m) > kEndTolerance_m) {
    r.fail(p + ".samples[0]", fmt::format("starts at ({}, {}) m, not at its state (0, 0)", first.x_m, first.y_m));
  }
  if (std::hypot(last.x_m - m.dx * res, last.y_m - m.dy * res) > kEndTolerance_m) {
    r.fail(fmt::format("{}.samples[{}]", p, samples.size() - 1),
           fmt::format("ends at ({}, {}) m, not on its end state ({}, {}) m", last.x_m, last.y_m, m.dx * res, m.dy * res));
  }
  const json& swept = r.array(j, p, "swept", set.footprints.size());
  if (swept.size() != set.footprints.size()) {
    r.fail(p + ".swept", fmt::format("{} footprints' cells, the set has {} footprints", swept.size(), set.footprints.size()));
  }
  for (std::size_t f = 0; f < swept.size(); ++f) {
    const std::string fp = fmt::format("{}.swept[{}]", p, f);
    if (!swept[f].is_array() || swept[f].size() > kMaxSamples) r.fail(fp, "expected an array of cell runs");
    std::vector<CellRun> runs;
    for (std::size_t k = 0; k < swept[f].size(); ++k) {
      const std::vector<double> v = r.numbers(swept[f][k], fmt::format("{}[{}]", fp, k), 3);
      const CellRun run{.dy = static_cast<int>(v[0]), .dx_begin = static_cast<int>(v[1]), .dx_end = static_cast<int>(v[2])};
      if (run.dy != v[0] || run.dx_begin != v[1] || run.dx_end != v[2] || run.dx_begin >= run.dx_end) {
        r.fail(fmt::format("{}[{}]", fp, k), fmt::format("expected integers dy, dx_begin < dx_end, got {}", swept[f][k].dump()));
      }
      runs.push_back(run);
    }
    m.swept.push_back(std::move(runs));
  }
  return m;
}

}  // namespace

std::string encode_primitive_set(const PrimitiveSet& set) {
  const LatticeConfig& c = set.config;
  json config{{"resolution_m", c.resolution_m},
              {"headings", c.headings},
              {"collision_cells_per_lattice_cell", c.collision_cells_per_lattice_cell},
              {"design_speed_m_s", c.design_speed_m_s},
              {"max_steering_rad", c.max_steering_rad},
              {"max_turn_chord_m", c.max_turn_chord_m},
              {"max_heading_change", c.max_heading_change},
              {"straight_steps", c.straight_steps},
              {"lane_changes", c.lane_changes},
              {"reverse", c.reverse},
              {"reverse_cost_factor", c.reverse_cost_factor},
              {"turn_cost_m_per_rad", c.turn_cost_m_per_rad},
              {"sample_spacing_m", c.sample_spacing_m}};
  json footprints = json::array();
  for (const Footprint& f : set.footprints) {
    json rectangles = json::array();
    for (const Rectangle& r : f.parts) rectangles.push_back({r.x_min_m, r.x_max_m, r.y_min_m, r.y_max_m});
    footprints.push_back({{"name", f.name}, {"rectangles", rectangles}});
  }
  json primitives = json::array();
  for (const MotionPrimitive& m : set.primitives) {
    json samples = json::array();
    for (const PrimitiveSample& s : m.samples) samples.push_back({s.s_m, s.x_m, s.y_m, s.theta_rad, s.steering_rad});
    json swept = json::array();
    for (const std::vector<CellRun>& runs : m.swept) {
      json cells = json::array();
      for (const CellRun& r : runs) cells.push_back({r.dy, r.dx_begin, r.dx_end});
      swept.push_back(std::move(cells));
    }
    primitives.push_back({{"start_heading", m.start_heading},
                          {"end_heading", m.end_heading},
                          {"dx", m.dx},
                          {"dy", m.dy},
                          {"reverse", m.reverse},
                          {"length_m", m.length_m},
                          {"cost", m.cost},
                          {"max_speed_m_s", m.max_speed_m_s},
                          {"max_abs_steering_rad", m.max_abs_steering_rad},
                          {"samples", std::move(samples)},
                          {"swept", std::move(swept)}});
  }
  const json file{{"format", kFormat},
                  {"version", kLatticeFileVersion},
                  {"config", config},
                  {"geometry", {{"wheelbase_m", set.geometry.wheelbase_m}, {"drive_wheel_radius_m", set.geometry.drive_wheel_radius_m}}},
                  {"limits",
                   {{"max_forward_speed_m_s", set.limits.max_forward_speed_m_s},
                    {"max_reverse_speed_m_s", set.limits.max_reverse_speed_m_s},
                    {"max_acceleration_m_s2", set.limits.max_acceleration_m_s2},
                    {"max_centripetal_m_s2", set.limits.max_centripetal_m_s2},
                    {"max_steering_rad", set.limits.max_steering_rad},
                    {"max_steering_rate_rad_s", set.limits.max_steering_rate_rad_s}}},
                  {"footprints", footprints},
                  {"primitives", primitives}};
  return file.dump() + "\n";
}

PrimitiveSet decode_primitive_set(const std::string& text, const std::string& name) {
  const Reader r(name);
  json file;
  try {
    file = json::parse(text);
  } catch (const json::parse_error& e) {
    // The parser's own text names the byte; its prefix ("[json.exception...]") is dropped.
    const std::string what = e.what();
    const auto colon = what.find("] ");
    throw LatticeFileError(fmt::format("{}: not JSON: {}", name, colon == std::string::npos ? what : what.substr(colon + 2)));
  }
  const json& format = r.member(file, "(file)", "format");
  if (format != kFormat) r.fail("format", fmt::format("expected \"{}\", got {}", kFormat, format.dump()));
  const int version = r.integer(file, "(file)", "version");
  if (version != kLatticeFileVersion) r.fail("version", fmt::format("{} is not the version read here ({})", version, kLatticeFileVersion));

  PrimitiveSet set;
  set.config = read_config(r, r.member(file, "(file)", "config"));
  const json& g = r.member(file, "(file)", "geometry");
  set.geometry = {.wheelbase_m = r.number(g, "geometry", "wheelbase_m"), .drive_wheel_radius_m = r.number(g, "geometry", "drive_wheel_radius_m")};
  const json& l = r.member(file, "(file)", "limits");
  set.limits = {.max_forward_speed_m_s = r.number(l, "limits", "max_forward_speed_m_s"),
                .max_reverse_speed_m_s = r.number(l, "limits", "max_reverse_speed_m_s"),
                .max_acceleration_m_s2 = r.number(l, "limits", "max_acceleration_m_s2"),
                .max_centripetal_m_s2 = r.number(l, "limits", "max_centripetal_m_s2"),
                .max_steering_rad = r.number(l, "limits", "max_steering_rad"),
                .max_steering_rate_rad_s = r.number(l, "limits", "max_steering_rate_rad_s")};
  const json& footprints = r.array(file, "(file)", "footprints", 16);
  if (footprints.empty()) r.fail("footprints", "no footprint");
  for (std::size_t i = 0; i < footprints.size(); ++i) {
    const std::string p = fmt::format("footprints[{}]", i);
    const json& n = r.member(footprints[i], p, "name");
    if (!n.is_string()) r.fail(p + ".name", "expected a string");
    Footprint f{.name = n.get<std::string>(), .parts = {}};
    const json& rectangles = r.array(footprints[i], p, "rectangles", 64);
    for (std::size_t k = 0; k < rectangles.size(); ++k) {
      const std::vector<double> v = r.numbers(rectangles[k], fmt::format("{}.rectangles[{}]", p, k), 4);
      f.parts.push_back({.x_min_m = v[0], .x_max_m = v[1], .y_min_m = v[2], .y_max_m = v[3]});
    }
    try {
      validate_footprint(f);
    } catch (const std::invalid_argument& e) {
      r.fail(p, e.what());
    }
    set.footprints.push_back(std::move(f));
  }
  const json& primitives = r.array(file, "(file)", "primitives", kMaxPrimitives);
  int heading = 0;
  set.heading_begin.push_back(0);
  for (std::size_t i = 0; i < primitives.size(); ++i) {
    const std::string p = fmt::format("primitives[{}]", i);
    MotionPrimitive m = read_primitive(r, primitives[i], p, set);
    if (m.start_heading < heading) r.fail(p + ".start_heading", fmt::format("{} after heading {}: primitives must be grouped by start heading", m.start_heading, heading));
    while (heading < m.start_heading) {
      set.heading_begin.push_back(static_cast<int>(i));
      ++heading;
    }
    set.primitives.push_back(std::move(m));
  }
  while (static_cast<int>(set.heading_begin.size()) <= set.config.headings) set.heading_begin.push_back(static_cast<int>(set.primitives.size()));
  return set;
}

void write_primitive_set(const std::filesystem::path& path, const PrimitiveSet& set) {
  try {
    write_file_atomically(path, encode_primitive_set(set));
  } catch (const std::runtime_error& e) {
    throw LatticeFileError(e.what());
  }
}

PrimitiveSet read_primitive_set(const std::filesystem::path& path) {
  if (std::filesystem::is_directory(path)) throw LatticeFileError(fmt::format("{}: is a directory, not a lattice file", path.string()));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LatticeFileError(fmt::format("{}: cannot be opened", path.string()));
  std::ostringstream text;
  text << in.rdbuf();
  return decode_primitive_set(text.str(), path.string());
}

}  // namespace apple::nav
