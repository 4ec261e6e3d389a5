#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace amr::dashboard {

/// JSON text that never throws: a robot's status strings come off the wire, and a byte that
/// is not UTF-8 would make dump() throw on an HTTP thread; it becomes U+FFFD instead.
std::string safe_dump(const nlohmann::json& j);

}  // namespace amr::dashboard
