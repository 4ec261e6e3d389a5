#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "amr/config/config_error.hpp"

namespace amr::config {

/// A constraint on a value read from YAML; its description completes "expected ...".
struct Check {
  std::optional<double> min;
  std::optional<double> max;
  bool min_exclusive = false;
  bool max_exclusive = false;
  std::vector<std::string> choices;  ///< for strings: the allowed values
};

inline Check at_least(double min) {
  Check c;
  c.min = min;
  return c;
}
inline Check greater_than(double min) {
  Check c = at_least(min);
  c.min_exclusive = true;
  return c;
}
inline Check at_most(double max) {
  Check c;
  c.max = max;
  return c;
}
inline Check in_range(double min, double max) {
  Check c = at_least(min);
  c.max = max;
  return c;
}
/// (min, max): both ends excluded.
inline Check strictly_between(double min, double max) {
  Check c = in_range(min, max);
  c.min_exclusive = true;
  c.max_exclusive = true;
  return c;
}
inline Check one_of(std::vector<std::string> choices) {
  Check c;
  c.choices = std::move(choices);
  return c;
}

/// Collects the problems of one file while it is read.
class IssueSink {
 public:
  explicit IssueSink(std::string file) : file_(std::move(file)) {}
  void add(std::string key_path, std::string message, int line);
  const std::string& file() const noexcept { return file_; }
  bool empty() const noexcept { return issues_.empty(); }
  /// Throws ConfigError when any problem was recorded.
  void throw_if_any() const;
  const std::vector<ConfigIssue>& issues() const noexcept { return issues_; }

 private:
  std::string file_;
  std::vector<ConfigIssue> issues_;
};

/// Reads one YAML mapping into typed fields, tracking the key path for messages.
///
/// `field()` keeps the default when the key is absent; `required()` reports it missing.
/// A wrong type or a value outside its Check is reported and the default kept. `finish()`
/// reports keys that no one read (unknown keys are never silently ignored).
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string key_path, IssueSink& sink);
  MapReader(const MapReader&) = delete;
  MapReader& operator=(const MapReader&) = delete;
  MapReader(MapReader&&) = default;
  ~MapReader() = default;

  template <class T>
  MapReader& field(std::string_view key, T& out, const Check& check = {}) {
    read(key, out, check, false);
    return *this;
  }
  template <class T>
  MapReader& required(std::string_view key, T& out, const Check& check = {}) {
    read(key, out, check, true);
    return *this;
  }

  /// A nested mapping; absent -> an empty reader (every field keeps its default).
  MapReader section(std::string_view key);
  /// True when the key is present (does not mark it read).
  bool has(std::string_view key) const;
  /// The raw node for custom parsing (marks the key read). Invalid node when absent.
  YAML::Node raw(std::string_view key);
  /// Reports a problem at `key` (for cross-field validation).
  void report(std::string_view key, const std::string& message);
  /// Reports every key present in the mapping that no field(), section() or raw() asked for.
  void finish();

  const std::string& key_path() const noexcept { return key_path_; }
  IssueSink& sink() noexcept { return *sink_; }
  std::string child_path(std::string_view key) const;
  static int line_of(const YAML::Node& node);

 private:
  template <class T>
  void read(std::string_view key, T& out, const Check& check, bool is_required);
  template <class T>
  bool convert(const YAML::Node& node, T& out) const;

  YAML::Node node_;
  std::string key_path_;
  IssueSink* sink_;
  std::set<std::string, std::less<>> used_;
  bool valid_mapping_ = true;
};

/// Loads and parses a YAML file; any failure (missing file, not YAML, not a mapping at the top)
/// is thrown as ConfigError naming the file.
YAML::Node load_yaml_file(const std::filesystem::path& path);

/// How a value was written, for "got ..." in messages: numbers bare, strings quoted,
/// "a mapping", "a list of N items", "nothing (null)".
std::string describe_node(const YAML::Node& node);
/// "expected ..." text of a Check applied to a type described as `type_text`.
std::string describe_expected(std::string_view type_text, const Check& check);

namespace detail {

template <class T>
struct IsStdArray : std::false_type {};
template <class U, std::size_t N>
struct IsStdArray<std::array<U, N>> : std::true_type {};
template <class T>
struct IsStdVector : std::false_type {};
template <class U, class A>
struct IsStdVector<std::vector<U, A>> : std::true_type {};

bool passes(double value, const Check& check);
bool passes(const std::string& value, const Check& check);
bool parse_double(const YAML::Node& node, double& out);
bool parse_integer(const YAML::Node& node, long long& out);

}  // namespace detail

template <class T>
bool MapReader::convert(const YAML::Node& node, T& out) const {
  if constexpr (std::is_same_v<T, bool>) {
    if (!node.IsScalar()) {
      return false;
    }
    try {
      out = node.as<bool>();
      return true;
    } catch (const YAML::Exception&) {
      return false;
    }
  } else if constexpr (std::is_integral_v<T>) {
    long long v = 0;
    if (!detail::parse_integer(node, v)) {
      return false;
    }
    if (!std::in_range<T>(v)) {
      return false;
    }
    out = static_cast<T>(v);
    return true;
  } else if constexpr (std::is_floating_point_v<T>) {
    double v = 0.0;
    if (!detail::parse_double(node, v)) {
      return false;
    }
    out = static_cast<T>(v);
    return true;
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!node.IsScalar()) {
      return false;
    }
    out = node.Scalar();
    return true;
  } else if constexpr (detail::IsStdArray<T>::value || detail::IsStdVector<T>::value) {
    if (!node.IsSequence()) {
      return false;
    }
    T result{};
    if constexpr (detail::IsStdArray<T>::value) {
      if (node.size() != result.size()) {
        return false;
      }
    } else {
      result.resize(node.size());
    }
    for (std::size_t i = 0; i < node.size(); ++i) {
      if (!convert(node[i], result[i])) {
        return false;
      }
    }
    out = std::move(result);
    return true;
  } else {
    static_assert(sizeof(T) == 0, "MapReader::field: unsupported type");
  }
}

template <class T>
std::string type_text() {
  if constexpr (std::is_same_v<T, bool>) {
    return "true or false";
  } else if constexpr (std::is_integral_v<T>) {
    return "an integer";
  } else if constexpr (std::is_floating_point_v<T>) {
    return "a number";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return "a string";
  } else if constexpr (detail::IsStdArray<T>::value) {
    return "a list of " + std::to_string(std::tuple_size_v<T>) + " " +
           (std::is_same_v<typename T::value_type, std::string> ? "strings" : "numbers");
  } else if constexpr (detail::IsStdArray<typename T::value_type>::value) {
    return "a list of [" +
           std::string(std::tuple_size_v<typename T::value_type> == 2 ? "x, y" : "...") +
           "] points";
  } else {
    return std::is_same_v<typename T::value_type, std::string> ? "a list of strings"
                                                               : "a list of numbers";
  }
}

template <class T>
void MapReader::read(std::string_view key, T& out, const Check& check, bool is_required) {
  used_.emplace(key);
  const std::string path = child_path(key);
  if (!valid_mapping_) {
    return;
  }
  const YAML::Node value = node_[std::string(key)];
  if (!value.IsDefined()) {
    if (is_required) {
      sink_->add(path, "missing; expected " + describe_expected(type_text<T>(), check),
                 line_of(node_));
    }
    return;
  }
  T parsed = out;
  bool ok = convert(value, parsed);
  if (ok) {
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      ok = detail::passes(static_cast<double>(parsed), check);
    } else if constexpr (std::is_same_v<T, std::string>) {
      ok = detail::passes(parsed, check);
    } else if constexpr (detail::IsStdArray<T>::value || detail::IsStdVector<T>::value) {
      for (const auto& element : parsed) {
        if constexpr (std::is_arithmetic_v<typename T::value_type>) {
          ok = ok && detail::passes(static_cast<double>(element), check);
        } else if constexpr (std::is_same_v<typename T::value_type, std::string>) {
          ok = ok && detail::passes(element, check);
        }
      }
    }
  }
  if (!ok) {
    sink_->add(
        path,
        "expected " + describe_expected(type_text<T>(), check) + ", got " + describe_node(value),
        line_of(value));
    return;
  }
  out = std::move(parsed);
}

}  // namespace amr::config
