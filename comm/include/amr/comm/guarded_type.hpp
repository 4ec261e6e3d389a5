#pragma once

#include <exception>
#include <string>
#include <utility>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "amr/comm/wire_health.hpp"

namespace amr::comm {

/// The fastddsgen TopicDataType `PubSubT` with a deserialize() that survives any payload.
///
/// The generated deserialize() catches only NotEnoughMemoryException: an unknown
/// encapsulation (an XCDR2 header `00 07`, a parameter list) throws BadParamException out of
/// Fast DDS's listener thread and terminates the process. Here every exception (and a
/// `false` from the generated code) becomes a refused sample reported to
/// thread_decode_context(), and the output is written only when the whole payload decoded,
/// so no half-decoded message is ever seen. Every topic of the project registers its type
/// through this wrapper (typed_pubsub.hpp), which makes it the one place where malformed
/// payloads are caught.
template <class PubSubT>
class GuardedType final : public PubSubT {
 public:
  using Message = typename PubSubT::type;

  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    DecodeContext& ctx = thread_decode_context();
    if (payload == nullptr || data == nullptr) {
      return refuse(ctx, "no payload");
    }
    if (payload->length < 4 || payload->data == nullptr) {
      return refuse(ctx, "payload of " + std::to_string(payload->length) +
                             " bytes, shorter than the 4-byte encapsulation header");
    }
    try {
      Message decoded;
      if (!PubSubT::deserialize(payload, &decoded)) {
        return refuse(ctx,
                      "payload ends before the message does (truncated, or a length larger "
                      "than the bytes that follow)");
      }
      *static_cast<Message*>(data) = std::move(decoded);
      ctx.last_ok = true;
      return true;
    } catch (const std::exception& e) {
      return refuse(ctx, e.what());
    } catch (...) {
      return refuse(ctx, "unknown exception while decoding");
    }
  }

 private:
  static bool refuse(DecodeContext& ctx, std::string reason) {
    ctx.last_ok = false;
    ctx.last_reason = std::move(reason);
    if (ctx.health != nullptr) {
      ctx.health->note_malformed(ctx.last_reason);
    }
    return false;
  }
};

}  // namespace amr::comm
