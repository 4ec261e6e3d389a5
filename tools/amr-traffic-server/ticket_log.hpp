#pragma once

#include <string>
#include <vector>

#include "amr/traffic/ticket.hpp"

namespace amr::tools {

/// One line of the server's ticket log (`amr-traffic-server --log-tickets`): a ticket as it
/// arrived and what the arbiter answered, stamped with the server's own clock [s since
/// start]. Tests read it to know when each request reached the arbiter (e.g. whether two
/// requests fell within the contention window, the precondition of a priority decision):
///   ticket t=12.345 reserve narrow by amr_a priority 1 seq 3: queued place 1; granted amr_b
std::string ticket_log_line(double t_s, const traffic::Ticket& ticket,
                            const std::vector<traffic::TicketReply>& replies);

/// What the arbiter decided without a ticket: on its timer ("tick") or for an operator
/// ("operator release narrow"):
///   ticket t=12.845 tick: granted narrow to amr_b
std::string event_log_line(double t_s, const std::string& what,
                           const std::vector<traffic::TicketReply>& replies);

}  // namespace amr::tools
