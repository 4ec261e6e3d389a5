// GuardedType: the deserializer every reader of the project uses refuses any payload that
// does not decode (issue 17), with the reason, without throwing and without writing a
// half-decoded message, and counts the refusal for the reader taking on this thread;
// ReaderHealth counts and rate-limits.
#include "amr/comm/guarded_type.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "amr/comm/wire_health.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"

namespace amr::comm {
namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

std::vector<std::uint8_t> ticket_bytes() {
  msg::Ticket t;
  t.robot_id("amr_a");
  t.region_ids({"narrow"});
  t.session(3);
  t.seq(9);
  msg::TicketPubSubType type;
  SerializedPayload_t p(type.getSerializedSizeProvider(&t)());
  EXPECT_TRUE(type.serialize(&t, &p));
  return {p.data, p.data + p.length};
}

/// Decodes `bytes`; the output starts as a marker ticket so a write on refusal shows.
bool decode(const std::vector<std::uint8_t>& bytes, msg::Ticket& out, std::string& reason) {
  GuardedType<msg::TicketPubSubType> type;
  SerializedPayload_t p(static_cast<std::uint32_t>(bytes.size() + 1));
  if (!bytes.empty()) {
    std::memcpy(p.data, bytes.data(), bytes.size());
  }
  p.length = static_cast<std::uint32_t>(bytes.size());
  out = msg::Ticket{};
  out.robot_id("marker");
  auto health = reader_health("rt/guarded_type_test", "unit");
  DecodeContext& ctx = thread_decode_context();
  ctx = {};
  ctx.health = health.get();
  const auto before = health->malformed();
  ::testing::internal::CaptureStderr();  // the rate-limited log
  const bool ok = type.deserialize(&p, &out);
  (void)::testing::internal::GetCapturedStderr();
  ctx.health = nullptr;
  EXPECT_EQ(ok, ctx.last_ok);
  EXPECT_EQ(health->malformed() - before, ok ? 0U : 1U) << "each refusal counted once";
  reason = ctx.last_reason;
  return ok;
}

TEST(GuardedType, DecodesAValidSample) {
  msg::Ticket t;
  std::string why;
  ASSERT_TRUE(decode(ticket_bytes(), t, why)) << why;
  EXPECT_EQ(t.robot_id(), "amr_a");
  EXPECT_EQ(t.seq(), 9U);
}

TEST(GuardedType, RefusesAnXcdr2HeaderThatThrowsInTheGeneratedCode) {
  auto b = ticket_bytes();
  b[1] = 0x07;  // XCDR2 little endian: BadParamException in Cdr::read_encapsulation
  msg::TicketPubSubType plain;
  SerializedPayload_t p(static_cast<std::uint32_t>(b.size()));
  std::memcpy(p.data, b.data(), b.size());
  p.length = static_cast<std::uint32_t>(b.size());
  msg::Ticket scratch;
  EXPECT_ANY_THROW(plain.deserialize(&p, &scratch)) << "the unguarded type throws (issue 17)";
  msg::Ticket t;
  std::string why;
  EXPECT_FALSE(decode(b, t, why));
  EXPECT_NE(why.find("Unexpected CDR type"), std::string::npos) << why;
  EXPECT_EQ(t.robot_id(), "marker") << "nothing written on refusal";
}

TEST(GuardedType, RefusesATruncatedSampleWithoutWritingItsHead) {
  const auto full = ticket_bytes();
  for (std::size_t keep = 0; keep < full.size(); ++keep) {
    msg::Ticket t;
    std::string why;
    EXPECT_FALSE(decode({full.begin(), full.begin() + static_cast<std::ptrdiff_t>(keep)}, t, why))
        << keep << " of " << full.size() << " bytes accepted";
    EXPECT_FALSE(why.empty());
    EXPECT_EQ(t.robot_id(), "marker") << "a half-decoded ticket leaked at " << keep << " bytes";
  }
}

TEST(GuardedType, RefusesHugeLengthsAndForeignHeaders) {
  auto huge = ticket_bytes();
  const std::uint32_t len = 0xFFFFFFF0U;
  std::memcpy(huge.data() + 4, &len, sizeof len);  // robot_id's length
  msg::Ticket t;
  std::string why;
  EXPECT_FALSE(decode(huge, t, why));
  for (const int kind : {0x04, 0x06, 0x07, 0x08, 0x0a, 0x0b, 0xff}) {
    auto b = ticket_bytes();
    b[1] = static_cast<std::uint8_t>(kind);
    EXPECT_FALSE(decode(b, t, why)) << "encapsulation kind " << kind;
  }
  auto b = ticket_bytes();
  b[0] = 0x01;
  EXPECT_FALSE(decode(b, t, why)) << "non-zero first byte";
}

TEST(ReaderHealth, CountsEveryDropAndIsSharedPerTopicAndReader) {
  auto a = reader_health("rt/test_health", "reader_x");
  auto again = reader_health("rt/test_health", "reader_x");
  auto other = reader_health("rt/test_health", "reader_y");
  EXPECT_EQ(a.get(), again.get());
  EXPECT_NE(a.get(), other.get());
  ::testing::internal::CaptureStderr();
  for (int i = 0; i < 1000; ++i) {
    a->note_malformed("bad");
  }
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(a->malformed(), 1000U);
  EXPECT_EQ(other->malformed(), 0U);
  // The first three, then one per 5 s: a burst logs three lines, not a thousand.
  std::size_t lines = 0;
  for (const char c : log) {
    lines += c == '\n' ? 1 : 0;
  }
  EXPECT_EQ(lines, ReaderHealth::kLoggedFirst) << log;
  EXPECT_NE(log.find("rt/test_health (reader reader_x): dropped an undecodable sample: bad (1 "
                     "so far)"),
            std::string::npos)
      << log;
  const auto rows = wire_health();
  bool found = false;
  for (const auto& r : rows) {
    found = found || (r.topic == "rt/test_health" && r.reader == "reader_x" && r.malformed == 1000);
  }
  EXPECT_TRUE(found);
  EXPECT_NE(format_wire_health(rows).find("rt/test_health  reader=reader_x  malformed=1000"),
            std::string::npos);
  EXPECT_NE(malformed_summary(rows).find("rt/test_health 1000"), std::string::npos);
}

}  // namespace
}  // namespace amr::comm
