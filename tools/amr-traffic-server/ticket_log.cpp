#include "ticket_log.hpp"

#include <cstdio>

namespace amr::tools {
namespace {

std::string ids(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& id : v) {
    out += (out.empty() ? "" : ",") + id;
  }
  return out;
}

std::string stamp(double t_s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "ticket t=%.3f ", t_s);
  return buf;
}

/// "granted narrow to amr_b", "queued narrow for amr_a place 2", "denied ... (reason)".
std::string effect(const traffic::TicketReply& r) {
  std::string out = std::string(traffic::to_string(r.status)) + " " + ids(r.region_ids) +
                    (r.status == traffic::ReplyStatus::granted ? " to " : " for ") + r.robot_id;
  if (r.status == traffic::ReplyStatus::queued) {
    out += " place " + std::to_string(r.queue_place);
  }
  if (r.reason != traffic::ReplyReason::none) {
    out += " (" + std::string(traffic::to_string(r.reason)) + ")";
  }
  return out;
}

std::string effects(const std::vector<traffic::TicketReply>& replies) {
  std::string out;
  for (const auto& r : replies) {
    out += (out.empty() ? "" : "; ") + effect(r);
  }
  return out.empty() ? "no reply" : out;
}

}  // namespace

std::string ticket_log_line(double t_s, const traffic::Ticket& t,
                            const std::vector<traffic::TicketReply>& replies) {
  return stamp(t_s) + std::string(traffic::to_string(t.action)) + " " + ids(t.region_ids) + " by " +
         t.robot_id + " priority " + std::to_string(t.priority) + " seq " + std::to_string(t.seq) +
         ": " + effects(replies);
}

std::string event_log_line(double t_s, const std::string& what,
                           const std::vector<traffic::TicketReply>& replies) {
  return stamp(t_s) + what + ": " + effects(replies);
}

}  // namespace amr::tools
