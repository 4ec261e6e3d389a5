#pragma once
// A DDS writer of raw bytes under a real type name: what a foreign DDS implementation or a
// broken robot can put on a topic, byte for byte, past every sender-side check.
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "amr/comm/participant.hpp"
#include "amr/comm/qos.hpp"
#include "amr/comm/topics.hpp"

namespace amr::test {

/// One sample: the whole serialized payload, encapsulation header included.
struct RawSample {
  std::vector<std::uint8_t> bytes;
};

/// Serializes a RawSample as its bytes; registered under `type_name` ("amr::msg::Ticket") it
/// matches the project's readers of that type.
class RawType final : public eprosima::fastdds::dds::TopicDataType {
 public:
  static constexpr std::uint32_t kMaxBytes = 64 * 1024;
  explicit RawType(const std::string& type_name) {
    setName(type_name.c_str());
    m_typeSize = kMaxBytes + 4;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const auto& s = *static_cast<RawSample*>(data);
    if (s.bytes.size() > payload->max_size) {
      return false;
    }
    std::memcpy(payload->data, s.bytes.data(), s.bytes.size());
    payload->length = static_cast<std::uint32_t>(s.bytes.size());
    return true;
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* /*payload*/,
                   void* /*data*/) override {
    return false;  // write-only
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] {
      return static_cast<std::uint32_t>(static_cast<RawSample*>(data)->bytes.size()) + 4;
    };
  }
  void* createData() override { return new RawSample(); }
  void deleteData(void* data) override { delete static_cast<RawSample*>(data); }
  bool getKey(void* /*data*/, eprosima::fastrtps::rtps::InstanceHandle_t* /*handle*/,
              bool /*force_md5*/) override {
    return false;
  }
};

/// A writer of raw samples on `topic` with the QoS the project's own writer of that topic
/// offers (so it matches the same readers).
class RawWriter {
 public:
  RawWriter(std::shared_ptr<comm::Participant> participant, comm::Topic topic,
            const std::string& type_name, const std::string& robot_id = {})
      : participant_(std::move(participant)), name_(participant_->topic_name(topic, robot_id)) {
    auto t =
        participant_->topic(name_, eprosima::fastdds::dds::TypeSupport(new RawType(type_name)));
    if (t) {
      auto qos = comm::writer_qos(topic);
      // Every sample of the flood counts: keep them until the readers acknowledged them.
      qos.history().depth = 256;
      writer_ = participant_->publisher()->create_datawriter(*t, qos);
    }
  }
  ~RawWriter() {
    if (writer_ != nullptr) {
      participant_->publisher()->delete_datawriter(writer_);
    }
  }
  RawWriter(const RawWriter&) = delete;
  RawWriter& operator=(const RawWriter&) = delete;

  bool ok() const noexcept { return writer_ != nullptr; }
  const std::string& name() const noexcept { return name_; }
  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count;
  }
  bool write(const std::vector<std::uint8_t>& bytes) {
    RawSample s{bytes};
    return writer_->write(&s);
  }
  /// Reliable topics: waits until every matched reader acknowledged what was written.
  void wait_acknowledged(std::chrono::milliseconds timeout) {
    (void)writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
        static_cast<std::int32_t>(timeout.count() / 1000),
        static_cast<std::uint32_t>((timeout.count() % 1000) * 1'000'000)));
  }

 private:
  std::shared_ptr<comm::Participant> participant_;
  std::string name_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

}  // namespace amr::test
