#pragma once
// Malformed payloads made from a valid serialized sample, one kind after the other.
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

namespace amr::test {

/// The kinds, in the order malformed() cycles through them.
inline constexpr const char* kMalformedKinds[] = {
    "xcdr2_header",    // the sample behind an XCDR2 encapsulation `00 07` (issue 17's crash)
    "random_bytes",    // CDR LE header, then noise
    "truncated",       // the valid sample cut short by 4 bytes or more (RTPS pads a payload
                       // to 4 bytes with zeros: a shorter cut can arrive as a valid sample)
    "huge_length",     // the first length (or field) after the header 0xFFFFFFF0, then the end
    "pl_cdr2_header",  // `00 0b` (PL_CDR2 LE): a parameter list we do not speak
    "two_bytes",       // shorter than an encapsulation header
};
// Every kind is undecodable for every message type (none can turn into another valid message
// that would change what the readers do): each delivered sample counts as malformed.
inline constexpr std::size_t kMalformedKindCount = std::size(kMalformedKinds);

/// The serialized payload of `msg` with the project's generated type `PubSubT`.
template <class PubSubT>
std::vector<std::uint8_t> serialized(typename PubSubT::type msg) {
  PubSubT type;
  eprosima::fastrtps::rtps::SerializedPayload_t p(type.getSerializedSizeProvider(&msg)());
  if (!type.serialize(&msg, &p)) {
    return {};
  }
  return {p.data, p.data + p.length};
}

/// Malformed sample number `i` (kind i % kMalformedKindCount) made from `valid`.
inline std::vector<std::uint8_t> malformed(const std::vector<std::uint8_t>& valid, std::size_t i,
                                           std::mt19937& rng) {
  std::vector<std::uint8_t> b = valid;
  auto pick = [&](std::size_t lo, std::size_t hi) {
    return std::uniform_int_distribution<std::size_t>(lo, hi)(rng);
  };
  switch (i % kMalformedKindCount) {
    case 0:
      b[1] = 0x07;
      break;
    case 1: {
      b.assign(pick(5, 300), 0);
      b[1] = 0x01;
      for (std::size_t k = 4; k < b.size(); ++k) {
        b[k] = static_cast<std::uint8_t>(pick(0, 255));
      }
      break;
    }
    case 2:
      b.resize(pick(4, b.size() - 4));
      break;
    case 3: {
      const std::uint32_t huge = 0xFFFFFFF0U;
      b.resize(8);
      std::memcpy(b.data() + 4, &huge, sizeof huge);
      break;
    }
    case 4:
      b[1] = 0x0b;
      break;
    default:
      b = {0x00, 0x01};
      break;
  }
  return b;
}

}  // namespace amr::test
