#include "tune_grid.hpp"

#include <set>
#include <sstream>

#include "args.hpp"

namespace amr::tools::tune {

namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) {
    return {};
  }
  const auto last = s.find_last_not_of(" \t");
  return s.substr(first, last - first + 1);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(s);
  while (std::getline(in, part, sep)) {
    parts.push_back(trim(part));
  }
  if (!s.empty() && s.back() == sep) {
    parts.emplace_back();
  }
  return parts;
}

struct Axis {
  std::string key;
  std::vector<std::string> values;
};

std::vector<Axis> parse_axes(const std::string& grid) {
  std::vector<Axis> axes;
  std::set<std::string> seen;
  for (const std::string& item : split(grid, ';')) {
    if (item.empty()) {
      continue;  // a trailing ';' is harmless
    }
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw UsageError("--grid: expected key=value[,value...] separated by ';', got \"" + item +
                       "\"");
    }
    Axis axis{trim(item.substr(0, eq)), split(item.substr(eq + 1), ',')};
    for (const std::string& v : axis.values) {
      if (v.empty()) {
        throw UsageError("--grid: " + axis.key + ": expected a value between the commas, got \"" +
                         item + "\"");
      }
    }
    if (axis.values.empty()) {
      throw UsageError("--grid: " + axis.key + ": expected at least one value");
    }
    if (!seen.insert(axis.key).second) {
      throw UsageError("--grid: " + axis.key + " appears twice");
    }
    axes.push_back(std::move(axis));
  }
  if (axes.empty()) {
    throw UsageError("--grid: expected at least one key=value[,value...]");
  }
  return axes;
}

}  // namespace

std::string ParamSet::label() const {
  std::string out;
  for (const auto& o : overrides) {
    out += (out.empty() ? "" : " ") + o.key + "=" + o.value;
  }
  return out;
}

std::vector<ParamSet> expand_grid(const std::string& grid, const config::DwaConfig& base) {
  const std::vector<Axis> axes = parse_axes(grid);
  std::size_t count = 1;
  for (const Axis& a : axes) {
    count *= a.values.size();
    if (count > 10000) {
      throw UsageError("--grid: expected at most 10000 parameter sets");
    }
  }
  std::vector<ParamSet> sets;
  sets.reserve(count);
  for (std::size_t index = 0; index < count; ++index) {
    ParamSet set;
    std::size_t rest = index;
    std::vector<std::size_t> pick(axes.size());
    for (std::size_t a = axes.size(); a-- > 0;) {
      pick[a] = rest % axes[a].values.size();
      rest /= axes[a].values.size();
    }
    for (std::size_t a = 0; a < axes.size(); ++a) {
      set.overrides.push_back({axes[a].key, axes[a].values[pick[a]]});
    }
    auto dwa = config::with_overrides(base, set.overrides, "--grid (" + set.label() + ")");
    if (!dwa) {
      throw UsageError(dwa.error().message);
    }
    set.dwa = *dwa;
    sets.push_back(std::move(set));
  }
  return sets;
}

}  // namespace amr::tools::tune
