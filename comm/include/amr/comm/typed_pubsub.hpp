#pragma once

#include <atomic>
#include <exception>
#include <functional>
#include <memory>
#include <string>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "amr/comm/guarded_type.hpp"
#include "amr/comm/participant.hpp"
#include "amr/comm/qos.hpp"
#include "amr/comm/topics.hpp"
#include "amr/comm/wire_health.hpp"
#include "amr/core/result.hpp"

namespace amr::comm {

/// Metadata of a received sample.
struct SampleMeta {
  std::int64_t source_timestamp_ns = 0;     ///< [ns] when the writer wrote it (CLOCK_REALTIME)
  std::int64_t reception_timestamp_ns = 0;  ///< [ns] when it arrived
  /// The GUID prefix of the participant whose writer sent it (Participant::
  /// authenticated_subject() ties it to a certificate when secure).
  ParticipantKey writer_participant{};
};

/// A DataWriter of one topic with the QoS of DESIGN.md. `PubSubT` is the fastddsgen
/// TopicDataType of the message `MsgT` (registered as GuardedType<PubSubT>: whichever of a
/// participant's writers and readers registers the type first, its readers are guarded).
template <class MsgT, class PubSubT>
class Writer {
 public:
  static core::Result<std::unique_ptr<Writer>> create(std::shared_ptr<Participant> participant,
                                                      Topic topic, std::string_view robot_id = {}) {
    const std::string name = participant->topic_name(topic, robot_id);
    auto t =
        participant->topic(name, eprosima::fastdds::dds::TypeSupport(new GuardedType<PubSubT>()));
    if (!t) {
      return t.error();
    }
    auto* w = participant->publisher()->create_datawriter(*t, writer_qos(topic));
    if (w == nullptr) {
      return core::make_error(core::ErrorCode::io_error, "cannot create a writer on " + name);
    }
    return std::unique_ptr<Writer>(new Writer(std::move(participant), w));
  }
  ~Writer() { participant_->publisher()->delete_datawriter(writer_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// False when Fast DDS refused the sample (history full of unacknowledged samples, ...).
  bool write(const MsgT& msg) { return writer_->write(const_cast<MsgT*>(&msg)); }
  /// Readers currently matched.
  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus s;
    writer_->get_publication_matched_status(s);
    return s.current_count;
  }
  eprosima::fastdds::dds::DataWriter* get() const noexcept { return writer_; }

 private:
  Writer(std::shared_ptr<Participant> p, eprosima::fastdds::dds::DataWriter* w)
      : participant_(std::move(p)), writer_(w) {}
  std::shared_ptr<Participant> participant_;
  eprosima::fastdds::dds::DataWriter* writer_;
};

/// A DataReader of one topic; `on_sample` runs on a Fast DDS listener thread for every sample
/// taken, `on_liveliness` when the number of alive matched writers goes to / from zero.
/// A sample whose payload does not decode (GuardedType) never reaches `on_sample`: it is
/// counted in this reader's ReaderHealth (wire_health.hpp), logged rate-limited, and dropped.
template <class MsgT, class PubSubT>
class Reader final : private eprosima::fastdds::dds::DataReaderListener {
 public:
  using SampleCallback = std::function<void(MsgT&&, const SampleMeta&)>;
  using LivelinessCallback = std::function<void(bool any_writer_alive)>;
  using MatchedCallback = std::function<void(int matched_writers)>;

  static core::Result<std::unique_ptr<Reader>> create(std::shared_ptr<Participant> participant,
                                                      Topic topic, std::string_view robot_id,
                                                      SampleCallback on_sample,
                                                      LivelinessCallback on_liveliness = {},
                                                      MatchedCallback on_matched = {}) {
    const std::string name = participant->topic_name(topic, robot_id);
    auto t =
        participant->topic(name, eprosima::fastdds::dds::TypeSupport(new GuardedType<PubSubT>()));
    if (!t) {
      return t.error();
    }
    std::unique_ptr<Reader> reader(new Reader(participant, std::move(on_sample),
                                              std::move(on_liveliness), std::move(on_matched)));
    reader->health_ = reader_health(name, participant->name());
    auto mask = eprosima::fastdds::dds::StatusMask::data_available()
                << eprosima::fastdds::dds::StatusMask::liveliness_changed()
                << eprosima::fastdds::dds::StatusMask::subscription_matched();
    reader->reader_ =
        participant->subscriber()->create_datareader(*t, reader_qos(topic), reader.get(), mask);
    if (reader->reader_ == nullptr) {
      return core::make_error(core::ErrorCode::io_error, "cannot create a reader on " + name);
    }
    return reader;
  }
  ~Reader() override {
    if (reader_ != nullptr) {
      participant_->subscriber()->delete_datareader(reader_);
    }
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  int alive_writers() const noexcept { return alive_.load(std::memory_order_acquire); }
  /// Samples of this topic this participant could not decode so far.
  std::uint64_t malformed() const noexcept { return health_->malformed(); }

 private:
  Reader(std::shared_ptr<Participant> p, SampleCallback s, LivelinessCallback l, MatchedCallback m)
      : participant_(std::move(p)),
        on_sample_(std::move(s)),
        on_liveliness_(std::move(l)),
        on_matched_(std::move(m)) {}

  void on_subscription_matched(
      eprosima::fastdds::dds::DataReader* /*reader*/,
      const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
    if (on_matched_) {
      on_matched_(s.current_count);
    }
  }

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    MsgT msg;
    eprosima::fastdds::dds::SampleInfo info;
    DecodeContext& ctx = thread_decode_context();
    ctx.health = health_.get();  // refusals inside the takes below count for this reader
    for (;;) {
      ctx.last_ok = true;
      if (reader->take_next_sample(&msg, &info) != ReturnCode_t::RETCODE_OK) {
        break;
      }
      if (!ctx.last_ok) {
        msg = MsgT{};  // a Fast DDS that hands a refused sample out: drop it (counted)
        continue;
      }
      if (!info.valid_data) {
        continue;
      }
      SampleMeta meta;
      meta.source_timestamp_ns = info.source_timestamp.to_ns();
      meta.reception_timestamp_ns = info.reception_timestamp.to_ns();
      for (std::size_t i = 0; i < meta.writer_participant.size(); ++i) {
        meta.writer_participant[i] = info.publication_handle.value[i];
      }
      if (on_sample_) {
        // A handler that throws (bad_alloc on a huge but well-formed sample) would end the
        // process from a Fast DDS thread: the sample is dropped and counted like an
        // undecodable one instead.
        try {
          on_sample_(std::move(msg), meta);
        } catch (const std::exception& e) {
          std::string why = "its handler threw: ";
          health_->note_malformed(why.append(e.what()));
        }
      }
      msg = MsgT{};
    }
    ctx.health = nullptr;
  }
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader* /*reader*/,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& s) override {
    const int before = alive_.exchange(s.alive_count, std::memory_order_acq_rel);
    if (on_liveliness_ && (before > 0) != (s.alive_count > 0)) {
      on_liveliness_(s.alive_count > 0);
    }
  }

  std::shared_ptr<Participant> participant_;
  SampleCallback on_sample_;
  LivelinessCallback on_liveliness_;
  MatchedCallback on_matched_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::shared_ptr<ReaderHealth> health_;
  std::atomic<int> alive_{0};
};

}  // namespace amr::comm
