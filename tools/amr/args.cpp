#include "args.hpp"

#include <charconv>
#include <cmath>

namespace amr::tools {

Args::Args(std::span<const std::string> argv, std::set<std::string> value_options,
           std::set<std::string> flag_options) {
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& word = argv[i];
    if (word.size() < 3 || word.rfind("--", 0) != 0) {
      positional_.push_back(word);
      continue;
    }
    std::string name = word.substr(2);
    std::optional<std::string> inline_value;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    if (flag_options.contains(name)) {
      if (inline_value) {
        throw UsageError("--" + name + " takes no value");
      }
      flags_.insert(name);
    } else if (value_options.contains(name)) {
      if (inline_value) {
        values_[name] = *inline_value;
      } else if (i + 1 < argv.size()) {
        values_[name] = argv[++i];
      } else {
        throw UsageError("--" + name + ": expected a value");
      }
    } else {
      throw UsageError("unknown option --" + name);
    }
  }
}

bool Args::flag(const std::string& name) const {
  return flags_.contains(name);
}
bool Args::has(const std::string& name) const {
  return values_.contains(name) || flags_.contains(name);
}

std::optional<std::string> Args::get(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) {
    return std::nullopt;
  }
  return it->second;
}

std::string Args::get_or(const std::string& name, const std::string& fallback) const {
  return get(name).value_or(fallback);
}

std::string Args::required(const std::string& name) const {
  const auto v = get(name);
  if (!v) {
    throw UsageError("--" + name + " is required");
  }
  return *v;
}

double Args::number_or(const std::string& name, double fallback) const {
  const auto v = get(name);
  if (!v) {
    return fallback;
  }
  double out = 0.0;
  const auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
  if (ec != std::errc() || ptr != v->data() + v->size() || !std::isfinite(out)) {
    throw UsageError("--" + name + ": expected a number, got \"" + *v + "\"");
  }
  return out;
}

long long Args::integer_or(const std::string& name, long long fallback) const {
  const auto v = get(name);
  if (!v) {
    return fallback;
  }
  long long out = 0;
  const auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
  if (ec != std::errc() || ptr != v->data() + v->size()) {
    throw UsageError("--" + name + ": expected an integer, got \"" + *v + "\"");
  }
  return out;
}

std::vector<std::string> Args::list_or(const std::string& name,
                                       std::vector<std::string> fallback) const {
  const auto v = get(name);
  if (!v) {
    return fallback;
  }
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= v->size()) {
    const auto comma = v->find(',', start);
    const auto end = comma == std::string::npos ? v->size() : comma;
    if (end > start) {
      out.push_back(v->substr(start, end - start));
    }
    if (comma == std::string::npos) {
      break;
    }
    start = comma + 1;
  }
  return out;
}

}  // namespace amr::tools
