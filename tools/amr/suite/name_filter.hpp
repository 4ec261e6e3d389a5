#pragma once

#include <regex.h>

#include <memory>
#include <string>

namespace amr::tools {

/// `amr suite --filter`: a POSIX extended regular expression searched for in a scenario name.
/// POSIX regcomp, not std::regex: GCC 12 reports -Wmaybe-uninitialized (an error with
/// -Werror) inside <regex> when it is built with the sanitizers at -O2.
class NameFilter {
 public:
  /// Throws std::invalid_argument carrying regerror's text for a pattern that does not compile.
  explicit NameFilter(const std::string& pattern);
  bool matches(const std::string& name) const;

 private:
  std::shared_ptr<regex_t> re_;  ///< shared: the options holding it are copied
};

}  // namespace amr::tools
