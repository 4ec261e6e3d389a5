#include "name_filter.hpp"

#include <stdexcept>

namespace amr::tools {

NameFilter::NameFilter(const std::string& pattern) {
  auto re = std::make_unique<regex_t>();
  if (const int rc = regcomp(re.get(), pattern.c_str(), REG_EXTENDED | REG_NOSUB); rc != 0) {
    char text[256] = {};
    regerror(rc, re.get(), text, sizeof text);
    throw std::invalid_argument(text);
  }
  re_ = std::shared_ptr<regex_t>(re.release(), [](regex_t* r) {
    regfree(r);
    delete r;
  });
}

bool NameFilter::matches(const std::string& name) const {
  return regexec(re_.get(), name.c_str(), 0, nullptr, 0) == 0;
}

}  // namespace amr::tools
