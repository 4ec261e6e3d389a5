#pragma once

#include <map>
#include <optional>
#include <set>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace amr::tools {

/// A command-line mistake; main() prints it with the usage text and exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// `--key value`, `--key=value` and `--flag` options plus positional words.
///
/// Construct with the option names that take a value and those that are bare flags; anything
/// else starting with "--" is a UsageError naming it. Getters convert and report bad values
/// ("--rate: expected a number, got \"fast\"").
class Args {
 public:
  Args(std::span<const std::string> argv, std::set<std::string> value_options,
       std::set<std::string> flag_options);

  const std::vector<std::string>& positional() const noexcept { return positional_; }
  bool flag(const std::string& name) const;
  bool has(const std::string& name) const;
  std::optional<std::string> get(const std::string& name) const;
  std::string get_or(const std::string& name, const std::string& fallback) const;
  std::string required(const std::string& name) const;
  double number_or(const std::string& name, double fallback) const;
  long long integer_or(const std::string& name, long long fallback) const;
  /// Comma-separated list: "1,2" -> {"1", "2"}.
  std::vector<std::string> list_or(const std::string& name,
                                   std::vector<std::string> fallback) const;

 private:
  std::map<std::string, std::string> values_;
  std::set<std::string> flags_;
  std::vector<std::string> positional_;
};

}  // namespace amr::tools
