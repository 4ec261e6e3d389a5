#pragma once

#include <string>
#include <string_view>

#include "amr/core/result.hpp"
#include "amr/traffic/ticket.hpp"

namespace amr::traffic {

/// The common name (CN) of a certificate subject in any of the usual spellings
/// ("CN=amr_a,O=AMR Site", "/O=AMR Site/CN=amr_a", "O = AMR Site, CN = amr_a"); "" if none.
/// On a secure site a robot's certificate has CN = its robot id (`amr keystore add`).
std::string common_name(std::string_view subject);

/// The shared `/ticket` topic: every robot may write it (DDS permissions cannot say "only
/// tickets carrying your own robot id"), so the server checks each ticket against the
/// authenticated certificate of the participant that wrote it. `subject` is that certificate's
/// subject ("" when the writer is not authenticated). OK only when its CN equals the ticket's
/// robot id; otherwise the error says whose ticket was written by whom, and the ticket must be
/// dropped without touching the arbiter (so the real robot's grants stay as they are).
core::Status check_ticket_identity(const Ticket& ticket, std::string_view subject);

}  // namespace amr::traffic
