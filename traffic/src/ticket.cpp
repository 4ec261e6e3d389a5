#include "amr/traffic/ticket.hpp"

namespace amr::traffic {

std::string_view to_string(TicketAction action) noexcept {
  switch (action) {
    case TicketAction::reserve:
      return "reserve";
    case TicketAction::release:
      return "release";
  }
  return "?";
}

std::string_view to_string(ReplyStatus status) noexcept {
  switch (status) {
    case ReplyStatus::granted:
      return "granted";
    case ReplyStatus::queued:
      return "queued";
    case ReplyStatus::denied:
      return "denied";
    case ReplyStatus::released:
      return "released";
  }
  return "?";
}

std::string_view to_string(ReplyReason reason) noexcept {
  switch (reason) {
    case ReplyReason::none:
      return "none";
    case ReplyReason::unknown_region:
      return "unknown_region";
    case ReplyReason::stale_seq:
      return "stale_seq";
    case ReplyReason::duplicate:
      return "duplicate";
    case ReplyReason::not_holder:
      return "not_holder";
    case ReplyReason::invalid_ticket:
      return "invalid_ticket";
    case ReplyReason::operator_release:
      return "operator_release";
    case ReplyReason::lost_outside:
      return "lost_outside";
    case ReplyReason::region_removed:
      return "region_removed";
    case ReplyReason::storage_error:
      return "storage_error";
    case ReplyReason::stale_epoch:
      return "stale_epoch";
    case ReplyReason::restarting:
      return "restarting";
  }
  return "?";
}

}  // namespace amr::traffic
