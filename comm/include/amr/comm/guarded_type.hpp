#pragma once

#include <exception>
#include <string>
#include <utility>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/topic/TopicDataType.hpp>

namespace amr::comm {

/// What the last GuardedType::deserialize() on this thread found wrong with its payload.
///
/// Why a side channel: Fast DDS 2.9 ignores deserialize()'s result on the take path
/// (ReadTakeCommand::deserialize_sample) and hands the half-filled sample out with
/// `valid_data` set, so a truncated ticket would arrive as a ticket with a default tail.
/// deserialize() runs on the thread that calls take, so the reader clears this before each
/// take and drops the sample when it is set afterwards (Reader in typed_pubsub.hpp).
struct DecodeFailure {
  bool failed = false;
  std::string reason;  ///< the CDR library's message, or why the payload was refused
};
/// This thread's record (thread_local).
DecodeFailure& thread_decode_failure() noexcept;

/// The fastddsgen TopicDataType `PubSubT` with a deserialize() that survives any payload.
///
/// The generated deserialize() catches only NotEnoughMemoryException: an unknown
/// encapsulation (an XCDR2 header `00 07`, a parameter list) throws BadParamException out of
/// Fast DDS's listener thread and terminates the process. Here every exception (and a
/// `false` from the generated code) becomes a refused sample recorded in
/// thread_decode_failure(), and the output is written only when the whole payload decoded,
/// so no half-decoded message is ever seen. Every topic of the project registers its type
/// through this wrapper (typed_pubsub.hpp), which makes it the one place where malformed
/// payloads are caught.
template <class PubSubT>
class GuardedType final : public PubSubT {
 public:
  using Message = typename PubSubT::type;

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    DecodeFailure& f = thread_decode_failure();
    if (payload == nullptr || data == nullptr) {
      f.failed = true;
      f.reason = "no payload";
      return false;
    }
    if (payload->length < 4 || payload->data == nullptr) {
      f.failed = true;
      f.reason = "payload of " + std::to_string(payload->length) +
                 " bytes, shorter than the 4-byte encapsulation header";
      return false;
    }
    try {
      Message decoded;
      if (!PubSubT::deserialize(payload, &decoded)) {
        f.failed = true;
        f.reason =
            "payload ends before the message does (truncated, or a length larger than "
            "the bytes that follow)";
        return false;
      }
      *static_cast<Message*>(data) = std::move(decoded);
      return true;
    } catch (const std::exception& e) {
      f.failed = true;
      f.reason = e.what();
    } catch (...) {
      f.failed = true;
      f.reason = "unknown exception while decoding";
    }
    return false;
  }
};

}  // namespace amr::comm
