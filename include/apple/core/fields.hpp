#pragma once
// Config fields: a config struct lists its fields once, in a `visit_fields` function template found by
// ADL next to the struct, and three visitors walk that list:
//   read_config      YAML -> struct; every key optional (the struct's values are the defaults), unknown
//                    keys, wrong types and sizes and constraint violations rejected naming file, line
//                    and dotted key;
//   write_config     struct -> YAML with every field, read back by read_config to exactly the same values;
//   document_config  a Markdown table: dotted key, type, default, constraint, description.
//
//   struct Aim {
//     double inside = 0.004;
//     int rows = 2;
//     Mode mode = Mode::kFast;
//   };
//   template <typename V>
//   void visit_fields(V& v, Aim& a) {
//     v.field("inside", a.inside, "m, how far inside its interval the controller aims", Range{0.0, 0.1});
//     v.field("rows", a.rows, "rows of the grid", AtLeast{1});
//     v.field("mode", a.mode, "how to approach", Names<Mode>{{Mode::kFast, "fast"}, {Mode::kSafe, "safe"}});
//     v.check(a.rows == 1 || a.inside < 0.05, "inside < 0.05 when rows > 1");  // after the fields it reads
//   }
//
// Field types: double, int, std::uint64_t, bool, std::string, enums (with a Names<E> table), Eigen
// vectors of double (fixed size, or dynamic within an optional compile-time maximum), std::vector<double>,
// nested structs with their own visit_fields (keys "outer.inner"), and std::optional of any of these
// (`null` is the empty optional; a missing key keeps the current value, as for every other type).

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "apple/core/config.hpp"

namespace apple {

// Constraints: the trailing arguments of a field call, any number of them. Positive, NonNegative, Range
// and AtLeast apply to a number or to each element of a vector; text() is what the docs and errors show.

/// Every value is valid (the same as passing no constraint).
struct NoCheck {
  [[nodiscard]] std::string text() const { return {}; }
};

struct Positive {
  [[nodiscard]] bool ok(double x) const { return x > 0.0; }
  [[nodiscard]] std::string text() const { return "> 0"; }
};

struct NonNegative {
  [[nodiscard]] bool ok(double x) const { return x >= 0.0; }
  [[nodiscard]] std::string text() const { return ">= 0"; }
};

/// lo <= x <= hi.
struct Range {
  double lo = 0.0;
  double hi = 0.0;
  [[nodiscard]] bool ok(double x) const { return lo <= x && x <= hi; }
  [[nodiscard]] std::string text() const;
};

/// x >= min, for counts.
struct AtLeast {
  int min = 0;
  [[nodiscard]] bool ok(double x) const { return x >= min; }
  [[nodiscard]] std::string text() const;
};

/// Exactly n elements, for a dynamically sized vector (a fixed-size one carries its size).
struct Size {
  std::size_t n = 0;
  [[nodiscard]] std::string text() const;
};

/// A custom rule on the whole value, `rule` reading after "expected":
/// `Check{[](const std::string& s) { return !s.empty(); }, "a non-empty name"}`.
template <class F>
struct Check {
  F predicate;
  std::string_view rule;
  [[nodiscard]] std::string text() const { return std::string(rule); }
};
template <class F>
Check(F, std::string_view) -> Check<F>;

/// The YAML names of an enum's values, required by an enum field:
/// `Names<Mode>{{Mode::kFast, "fast"}, {Mode::kSafe, "safe"}}`.
template <class E>
class Names {
 public:
  Names(std::initializer_list<std::pair<E, std::string_view>> entries) {
    for (const auto& [value, name] : entries) {
      values_.push_back(value);
      names_.push_back(name);
    }
  }
  [[nodiscard]] const std::vector<std::string_view>& names() const { return names_; }
  [[nodiscard]] E value(std::size_t index) const { return values_[index]; }
  /// Throws std::logic_error when the table lacks `value`: a bug in the table, not in the input.
  [[nodiscard]] std::string_view name(E value) const {
    for (std::size_t i = 0; i < values_.size(); ++i) {
      if (values_[i] == value) return names_[i];
    }
    throw std::logic_error("enum value " + std::to_string(static_cast<long long>(value)) + " has no name in its Names table");
  }
  [[nodiscard]] std::string text() const;

 private:
  std::vector<E> values_;
  std::vector<std::string_view> names_;
};

namespace detail {

/// Stands in for a visitor when testing whether a type has visit_fields.
struct FieldProbe {
  template <class... Args>
  void field(Args&&...);
  void check(bool, std::string_view);
};

template <class T>
inline constexpr bool kDependentFalse = false;

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

template <class T>
struct IsNames : std::false_type {};
template <class E>
struct IsNames<Names<E>> : std::true_type {};

template <class T>
struct IsCheck : std::false_type {};
template <class F>
struct IsCheck<Check<F>> : std::true_type {};

template <class T>
struct EigenVector : std::false_type {};
template <int Rows, int Options, int MaxRows>
struct EigenVector<Eigen::Matrix<double, Rows, 1, Options, MaxRows, 1>> : std::true_type {
  static constexpr bool kFixed = Rows != Eigen::Dynamic;
  static constexpr std::size_t kMaxSize =
      MaxRows == Eigen::Dynamic ? static_cast<std::size_t>(-1) : static_cast<std::size_t>(MaxRows);
};

template <class T>
constexpr bool resizable() {
  if constexpr (EigenVector<T>::value) {
    return !EigenVector<T>::kFixed;
  } else {
    return std::is_same_v<T, std::vector<double>>;
  }
}

template <class T>
inline constexpr bool kLeaf = std::is_same_v<T, double> || std::is_same_v<T, int> || std::is_same_v<T, std::uint64_t> ||
                              std::is_same_v<T, bool> || std::is_same_v<T, std::string>;

// The non-template halves, in fields.cpp.

/// A sequence of numbers of exactly `exact` or at most `max` elements; the error names the count.
[[nodiscard]] std::vector<double> read_numbers(const ConfigNode& node, std::optional<std::size_t> exact, std::size_t max);
/// The index of the node's string in `names`; the error lists the known names.
[[nodiscard]] std::size_t read_name(const ConfigNode& node, const std::vector<std::string_view>& names);
/// Throws "expected <expected>, got <got>" at `node`.
[[noreturn]] void fail_constraint(const ConfigNode& node, std::string_view expected, std::string_view got);
/// YAML scalars that read back to exactly the same value (doubles in their shortest exact form).
[[nodiscard]] std::string yaml_scalar(double value);
[[nodiscard]] std::string yaml_scalar(int value);
[[nodiscard]] std::string yaml_scalar(std::uint64_t value);
[[nodiscard]] std::string yaml_scalar(bool value);
/// Plain when it is a simple word, else double-quoted with escapes.
[[nodiscard]] std::string yaml_string(std::string_view value);
/// "[a, b, c]".
[[nodiscard]] std::string yaml_sequence(std::span<const double> values);
[[nodiscard]] std::string join(const std::vector<std::string_view>& names);
/// The non-empty texts joined with "; ".
[[nodiscard]] std::string join_constraints(const std::vector<std::string>& texts);

template <class... Cs>
std::optional<std::size_t> expected_size(const Cs&... constraints) {
  std::optional<std::size_t> size;
  ([&] {
    if constexpr (std::is_same_v<Cs, Size>) size = constraints.n;
  }(), ...);
  return size;
}

template <class E, class... Cs>
const Names<E>& names_of(const Cs&... constraints) {
  static_assert((std::is_same_v<Cs, Names<E>> + ... + 0) == 1, "an enum field takes exactly one Names<E>");
  const Names<E>* names = nullptr;
  ([&] {
    if constexpr (std::is_same_v<Cs, Names<E>>) names = &constraints;
  }(), ...);
  return *names;
}

/// The YAML text of a leaf value.
template <class T, class... Cs>
std::string to_text(const T& value, const Cs&... constraints) {
  if constexpr (std::is_enum_v<T>) {
    return yaml_string(names_of<T>(constraints...).name(value));
  } else if constexpr (std::is_same_v<T, std::string>) {
    return yaml_string(value);
  } else if constexpr (EigenVector<T>::value || std::is_same_v<T, std::vector<double>>) {
    return yaml_sequence({value.data(), static_cast<std::size_t>(value.size())});
  } else {
    static_assert(kLeaf<T>, "unsupported config field type");
    return yaml_scalar(value);
  }
}

}  // namespace detail

/// A config struct: a type with a `visit_fields(V&, T&)` overload found by ADL.
template <class T>
concept FieldStruct = std::is_class_v<T> && requires(T& value, detail::FieldProbe& probe) { visit_fields(probe, value); };

namespace detail {

template <class T>
std::string type_name() {
  if constexpr (IsOptional<T>::value) {
    return type_name<typename T::value_type>() + " or null";
  } else if constexpr (FieldStruct<T>) {
    return "map";
  } else if constexpr (std::is_enum_v<T>) {
    return "enum";
  } else if constexpr (EigenVector<T>::value) {
    if constexpr (EigenVector<T>::kFixed) {
      return "double[" + std::to_string(T::RowsAtCompileTime) + "]";
    } else if constexpr (T::MaxRowsAtCompileTime != Eigen::Dynamic) {
      return "double[<=" + std::to_string(T::MaxRowsAtCompileTime) + "]";
    } else {
      return "double[]";
    }
  } else if constexpr (std::is_same_v<T, std::vector<double>>) {
    return "double[]";
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    return "uint64";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return "string";
  } else {
    static_assert(kLeaf<T>, "unsupported config field type");
    return std::is_same_v<T, double> ? "double" : std::is_same_v<T, int> ? "int" : "bool";
  }
}

template <class... Cs>
std::string constraints_text(const Cs&... constraints) {
  return join_constraints({constraints.text()...});
}

/// Throws when `value` (just read from `node`) violates `constraint`; a misplaced constraint fails to compile.
template <class T, class C>
void enforce(const ConfigNode& node, const T& value, const C& constraint) {
  if constexpr (IsCheck<C>::value) {
    if (constraint.predicate(value)) return;
    if constexpr (std::is_enum_v<T> || FieldStruct<T>) {
      fail_constraint(node, constraint.rule, {});
    } else {
      fail_constraint(node, constraint.rule, to_text(value));
    }
  } else if constexpr (requires { constraint.ok(0.0); }) {
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      if (!constraint.ok(static_cast<double>(value))) fail_constraint(node, "a value " + constraint.text(), to_text(value));
    } else if constexpr (EigenVector<T>::value || std::is_same_v<T, std::vector<double>>) {
      for (std::size_t i = 0; i < static_cast<std::size_t>(value.size()); ++i) {
        const double x = value.data()[i];
        if (!constraint.ok(x)) fail_constraint(node.at(i), "a value " + constraint.text(), yaml_scalar(x));
      }
    } else {
      static_assert(kDependentFalse<T>, "a numeric constraint on a field that is neither a number nor a vector");
    }
  } else if constexpr (std::is_same_v<C, Size>) {
    static_assert(resizable<T>(), "Size applies to a dynamically sized vector");
  } else if constexpr (IsNames<C>::value) {
    static_assert(std::is_same_v<C, Names<T>>, "Names<E> applies to a field of enum type E");
  } else {
    static_assert(std::is_same_v<C, NoCheck>, "not a field constraint");
  }
}

}  // namespace detail

/// Reads a map onto a struct: the visitor of read_config.
class FieldReader {
 public:
  /// Throws ConfigError unless `node` is a map or null (nothing to read).
  explicit FieldReader(ConfigNode node);

  template <class T, class... Cs>
  void field(std::string_view key, T& value, std::string_view /*description*/, const Cs&... constraints) {
    known_.emplace_back(key);
    if (auto child = node_.find(key)) read(*child, value, constraints...);
  }

  /// Records a cross-field rule; finish() throws the first one that failed.
  void check(bool ok, std::string_view rule);

  /// Throws ConfigError on a key no field asked for (listing the known keys), then on a failed check.
  void finish() const;

  /// Reads `node` onto `value`: a struct through its fields, an optional as null or as its value (the
  /// constraints then apply to the value), a leaf as itself; then applies the constraints.
  template <class T, class... Cs>
  static void read(const ConfigNode& node, T& value, const Cs&... constraints) {
    if constexpr (detail::IsOptional<T>::value) {
      if (node.is_null()) {
        value.reset();
        return;
      }
      if (!value) value.emplace();
      read(node, *value, constraints...);
    } else {
      if constexpr (FieldStruct<T>) {
        FieldReader reader(node);
        visit_fields(reader, value);
        reader.finish();
      } else if constexpr (std::is_enum_v<T>) {
        const Names<T>& names = detail::names_of<T>(constraints...);
        value = names.value(detail::read_name(node, names.names()));
      } else if constexpr (detail::EigenVector<T>::value) {
        using Traits = detail::EigenVector<T>;
        const auto exact =
            Traits::kFixed ? std::optional<std::size_t>(T::RowsAtCompileTime) : detail::expected_size(constraints...);
        const std::vector<double> numbers = detail::read_numbers(node, exact, Traits::kMaxSize);
        value = Eigen::Map<const Eigen::VectorXd>(numbers.data(), static_cast<Eigen::Index>(numbers.size()));
      } else if constexpr (std::is_same_v<T, std::vector<double>>) {
        value = detail::read_numbers(node, detail::expected_size(constraints...), static_cast<std::size_t>(-1));
      } else {
        static_assert(detail::kLeaf<T>, "unsupported config field type");
        value = node.as<T>();
      }
      (detail::enforce(node, value, constraints), ...);
    }
  }

 private:
  ConfigNode node_;
  std::vector<std::string> known_;
  std::optional<std::string> failed_check_;
};

/// Block-style YAML text written key by key: the non-template half of FieldWriter.
class YamlText {
 public:
  /// Each line of `text` as a "# " comment line; nothing when empty.
  void comment(std::string_view text);
  /// "key: value", `value` already YAML (yaml_scalar, yaml_string, yaml_sequence or null).
  void scalar(std::string_view key, std::string_view value);
  /// "key:" opening a nested map up to end_map ("key: {}" when nothing was written in it).
  void begin_map(std::string_view key);
  void end_map();
  [[nodiscard]] std::string str() && { return std::move(text_); }

 private:
  void indent();

  std::string text_;
  std::vector<std::size_t> open_;  // text_.size() after each open map's "key:\n"
};

/// Writes every field as YAML: the visitor of write_config.
class FieldWriter {
 public:
  explicit FieldWriter(YamlText& out) : out_(out) {}

  template <class T, class... Cs>
  void field(std::string_view key, T& value, std::string_view /*description*/, const Cs&... constraints) {
    if constexpr (detail::IsOptional<T>::value) {
      if (value) {
        field(key, *value, {}, constraints...);
      } else {
        out_.scalar(key, "null");
      }
    } else if constexpr (FieldStruct<T>) {
      out_.begin_map(key);
      visit_fields(*this, value);
      out_.end_map();
    } else {
      out_.scalar(key, detail::to_text(value, constraints...));
    }
  }

  void check(bool /*ok*/, std::string_view /*rule*/) const {}

 private:
  YamlText& out_;
};

/// Collects one table row per dotted key and the cross-field checks: the visitor of document_config.
class FieldDocumenter {
 public:
  template <class T, class... Cs>
  void field(std::string_view key, T& value, std::string_view description, const Cs&... constraints) {
    const std::string path = prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
    const std::string constraint = detail::constraints_text(constraints...);
    if constexpr (detail::IsOptional<T>::value) {
      using U = typename T::value_type;
      if constexpr (FieldStruct<U>) {
        add_row(path, detail::type_name<T>(), value ? "" : "null", constraint, description);
        U inner = value.value_or(U{});  // an empty optional's rows show what `key: {}` gives
        nest(path, inner);
      } else {
        const std::string default_value = value ? detail::to_text(*value, constraints...) : "null";
        add_row(path, detail::type_name<T>(), default_value, constraint, description);
      }
    } else if constexpr (FieldStruct<T>) {
      add_row(path, detail::type_name<T>(), "", constraint, description);
      nest(path, value);
    } else {
      add_row(path, detail::type_name<T>(), detail::to_text(value, constraints...), constraint, description);
    }
  }

  void check(bool /*ok*/, std::string_view rule);

  /// "| key | type | default | constraint | description |" rows, then the list of checks.
  [[nodiscard]] std::string markdown() const;

 private:
  struct Row {
    std::string key, type, default_value, constraint, description;
  };

  template <class T>
  void nest(const std::string& path, T& value) {
    std::string outer = std::exchange(prefix_, path);
    visit_fields(*this, value);
    prefix_ = std::move(outer);
  }
  void add_row(std::string key, std::string type, std::string default_value, std::string constraint,
               std::string_view description);

  std::string prefix_;  // dotted path of the struct being visited, "" at the top
  std::vector<Row> rows_;
  std::vector<std::pair<std::string, std::string>> checks_;  // (struct path, rule)
};

/// Reads `node` (a map, or null for "nothing to change") onto `value`: a missing key keeps the current
/// value. Throws ConfigError naming file, line and dotted key on an unknown key, a wrong type or size, an
/// unknown enum name, a constraint violation or a failed check; `value` is then unchanged.
template <FieldStruct T>
void read_config(const ConfigNode& node, T& value) {
  T result = value;
  FieldReader::read(node, result);
  value = std::move(result);
}

/// Every field of `value` as YAML text, preceded by `header` as comment lines; read_config reads it
/// back to exactly the same values.
template <FieldStruct T>
[[nodiscard]] std::string write_config(const T& value, std::string_view header = {}) {
  T copy = value;  // visit_fields takes T&
  YamlText out;
  out.comment(header);
  FieldWriter writer(out);
  visit_fields(writer, copy);
  return std::move(out).str();
}

/// A Markdown table of every dotted key of T with its type, default (from `value`), constraint and
/// description, followed by the cross-field checks.
template <FieldStruct T>
[[nodiscard]] std::string document_config(const T& value = T{}) {
  T copy = value;
  FieldDocumenter documenter;
  visit_fields(documenter, copy);
  return documenter.markdown();
}

template <class E>
std::string Names<E>::text() const {
  return "one of " + detail::join(names_);
}

}  // namespace apple
