#include "amr/traffic/ticket_identity.hpp"

#include <cctype>

namespace amr::traffic {
namespace {

bool separator(char c) {
  return c == ',' || c == '/' || c == '+' || c == ';';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front())) != 0) {
    s.remove_prefix(1);
  }
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())) != 0) {
    s.remove_suffix(1);
  }
  return s;
}

}  // namespace

std::string common_name(std::string_view subject) {
  std::size_t start = 0;
  while (start <= subject.size()) {
    std::size_t end = start;
    while (end < subject.size() && !separator(subject[end])) {
      ++end;
    }
    const std::string_view part = trim(subject.substr(start, end - start));
    const auto eq = part.find('=');
    if (eq != std::string_view::npos) {
      const std::string_view key = trim(part.substr(0, eq));
      if (key.size() == 2 && (key[0] == 'C' || key[0] == 'c') && (key[1] == 'N' || key[1] == 'n')) {
        return std::string(trim(part.substr(eq + 1)));
      }
    }
    start = end + 1;
  }
  return {};
}

core::Status check_ticket_identity(const Ticket& ticket, std::string_view subject) {
  if (subject.empty()) {
    return core::make_error(core::ErrorCode::state_error,
                            "ticket of \"" + ticket.robot_id + "\" seq " +
                                std::to_string(ticket.seq) +
                                " from a writer that is not authenticated: denied");
  }
  const std::string cn = common_name(subject);
  if (cn.empty() || cn != ticket.robot_id) {
    return core::make_error(core::ErrorCode::state_error,
                            "ticket of \"" + ticket.robot_id + "\" seq " +
                                std::to_string(ticket.seq) + " written by identity \"" +
                                std::string(subject) + "\" (robot \"" + cn +
                                "\"): denied, a robot may only send its own tickets");
  }
  return {};
}

}  // namespace amr::traffic
