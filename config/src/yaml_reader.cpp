#include "amr/config/yaml_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>

namespace amr::config {

std::string ConfigIssue::to_string() const {
  std::string s = file + ": ";
  if (!key_path.empty()) {
    s += key_path + ": ";
  }
  s += message;
  if (line > 0) {
    s += " (line " + std::to_string(line) + ")";
  }
  return s;
}

namespace {

std::string join_issues(const std::vector<ConfigIssue>& issues) {
  std::string s;
  for (const auto& issue : issues) {
    if (!s.empty()) {
      s += '\n';
    }
    s += issue.to_string();
  }
  return s;
}

std::string format_number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// Levenshtein distance, for "did you mean" on unknown keys.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) {
    row[j] = j;
  }
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0U : 1U)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

ConfigError::ConfigError(std::vector<ConfigIssue> issues)
    : std::runtime_error(join_issues(issues)), issues_(std::move(issues)) {}

void IssueSink::add(std::string key_path, std::string message, int line) {
  issues_.push_back(ConfigIssue{file_, std::move(key_path), std::move(message), line});
}

void IssueSink::throw_if_any() const {
  if (!issues_.empty()) {
    throw ConfigError(issues_);
  }
}

MapReader::MapReader(const YAML::Node& node, std::string key_path, IssueSink& sink)
    : node_(node), key_path_(std::move(key_path)), sink_(&sink) {
  if (!node_.IsDefined() || node_.IsNull()) {
    node_ = YAML::Node(YAML::NodeType::Map);
  } else if (!node_.IsMap()) {
    sink_->add(key_path_, "expected a mapping (key: value), got " + describe_node(node_),
               line_of(node_));
    valid_mapping_ = false;
  }
}

std::string MapReader::child_path(std::string_view key) const {
  return key_path_.empty() ? std::string(key) : key_path_ + "." + std::string(key);
}

int MapReader::line_of(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : 0;
}

MapReader MapReader::section(std::string_view key) {
  used_.emplace(key);
  YAML::Node child = valid_mapping_ ? node_[std::string(key)] : YAML::Node();
  return MapReader(child, child_path(key), *sink_);
}

bool MapReader::has(std::string_view key) const {
  return valid_mapping_ && node_[std::string(key)].IsDefined();
}

YAML::Node MapReader::raw(std::string_view key) {
  used_.emplace(key);
  return valid_mapping_ ? node_[std::string(key)] : YAML::Node();
}

void MapReader::report(std::string_view key, const std::string& message) {
  const YAML::Node value = valid_mapping_ ? node_[std::string(key)] : YAML::Node();
  sink_->add(child_path(key), message, value.IsDefined() ? line_of(value) : line_of(node_));
}

void MapReader::finish() {
  if (!valid_mapping_) {
    return;
  }
  for (const auto& entry : node_) {
    const std::string key = entry.first.Scalar();
    if (used_.contains(key)) {
      continue;
    }
    std::string message = "unknown key";
    std::string_view best;
    std::size_t best_distance = 3;  // suggest only close matches
    for (const auto& known : used_) {
      const std::size_t d = edit_distance(key, known);
      if (d < best_distance) {
        best_distance = d;
        best = known;
      }
    }
    if (!best.empty()) {
      message += " (did you mean '" + std::string(best) + "'?)";
    }
    sink_->add(child_path(key), message, line_of(entry.first));
  }
}

YAML::Node load_yaml_file(const std::filesystem::path& path) {
  IssueSink sink(path.string());
  std::ifstream in(path);
  if (!in) {
    sink.add("", std::string("cannot open file: ") + std::strerror(errno), 0);
    sink.throw_if_any();
  }
  try {
    YAML::Node root = YAML::Load(in);
    if (root.IsNull() || !root.IsDefined()) {
      return YAML::Node(YAML::NodeType::Map);
    }
    if (!root.IsMap()) {
      sink.add("", "expected a mapping (key: value) at the top level, got " + describe_node(root),
               MapReader::line_of(root));
      sink.throw_if_any();
    }
    return root;
  } catch (const YAML::ParserException& e) {
    sink.add("", "not valid YAML: " + e.msg, e.mark.line >= 0 ? e.mark.line + 1 : 0);
    sink.throw_if_any();
  }
  return {};
}

std::string describe_node(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) {
    return "nothing (null)";
  }
  if (node.IsMap()) {
    return "a mapping";
  }
  if (node.IsSequence()) {
    return "a list of " + std::to_string(node.size()) + " item" + (node.size() == 1 ? "" : "s");
  }
  double number = 0.0;
  if (detail::parse_double(node, number)) {
    return node.Scalar();
  }
  return "\"" + node.Scalar() + "\"";
}

std::string describe_expected(std::string_view type_text, const Check& check) {
  std::string s(type_text);
  if (!check.choices.empty()) {
    s = type_text.starts_with("a list") ? std::string(type_text) + ", each one of" : "one of";
    for (std::size_t i = 0; i < check.choices.size(); ++i) {
      s += (i == 0 ? " " : ", ") + check.choices[i];
    }
    return s;
  }
  if (check.min && check.max) {
    s += std::string(" in ") + (check.min_exclusive ? "(" : "[") + format_number(*check.min) +
         ", " + format_number(*check.max) + (check.max_exclusive ? ")" : "]");
  } else if (check.min) {
    s += (check.min_exclusive ? " > " : " >= ") + format_number(*check.min);
  } else if (check.max) {
    s += (check.max_exclusive ? " < " : " <= ") + format_number(*check.max);
  }
  return s;
}

namespace detail {

bool passes(double value, const Check& check) {
  if (check.min && (check.min_exclusive ? !(value > *check.min) : !(value >= *check.min))) {
    return false;
  }
  if (check.max && (check.max_exclusive ? !(value < *check.max) : !(value <= *check.max))) {
    return false;
  }
  return true;
}

bool passes(const std::string& value, const Check& check) {
  return check.choices.empty() ||
         std::find(check.choices.begin(), check.choices.end(), value) != check.choices.end();
}

bool parse_double(const YAML::Node& node, double& out) {
  if (!node.IsScalar()) {
    return false;
  }
  const std::string& text = node.Scalar();
  if (text.empty()) {
    return false;
  }
  // std::from_chars is locale-free and exact; YAML's ".5" / "+1" forms are accepted too.
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (*first == '+') {
    ++first;
  }
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || ptr != last || !std::isfinite(v)) {
    return false;  // NaN and infinities are never valid configuration values
  }
  out = v;
  return true;
}

bool parse_integer(const YAML::Node& node, long long& out) {
  if (!node.IsScalar()) {
    return false;
  }
  const std::string& text = node.Scalar();
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') {
    ++first;
  }
  int base = 10;
  if (last - first > 2 && first[0] == '0' && (first[1] == 'x' || first[1] == 'X')) {
    base = 16;  // CAN ids and object indices are naturally written in hex
    first += 2;
  }
  long long v = 0;
  const auto [ptr, ec] = std::from_chars(first, last, v, base);
  if (ec != std::errc() || ptr != last || first == last) {
    return false;
  }
  out = v;
  return true;
}

}  // namespace detail
}  // namespace amr::config
