#include "amr/comm/raw_latency.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "amr/comm/security.hpp"
#include "amr/comm/typed_pubsub.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"

namespace amr::comm {
namespace dds = eprosima::fastdds::dds;

namespace {

std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// Marks warm-up samples: not measured.
constexpr std::uint32_t kWarmUpVersion = 0xFFFFFFFFU;

class ProbeListener final : public dds::DataReaderListener {
 public:
  void on_data_available(dds::DataReader* reader) override {
    msg::Grid8 m;
    dds::SampleInfo info;
    DecodeContext& ctx = thread_decode_context();
    for (;;) {
      ctx.last_ok = true;
      if (reader->take_next_sample(&m, &info) != ReturnCode_t::RETCODE_OK) {
        break;
      }
      if (!ctx.last_ok || !info.valid_data) {
        continue;  // a foreign writer on the probe topic: not a measurement
      }
      std::lock_guard lock(mutex);
      if (m.version() == kWarmUpVersion) {
        warmed_up = true;
        cv.notify_all();
        continue;
      }
      const double ms =
          static_cast<double>(steady_ns() - static_cast<std::int64_t>(m.stamp_ns())) * 1e-6;
      samples.push_back(ms);
      cv.notify_all();
    }
  }
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<double> samples;
  bool warmed_up = false;
};

}  // namespace

LatencyStats summarize_latency(std::vector<double> samples_ms) {
  LatencyStats s;
  s.count = samples_ms.size();
  s.samples_ms = samples_ms;
  if (samples_ms.empty()) {
    return s;
  }
  std::sort(samples_ms.begin(), samples_ms.end());
  auto rank = [&](double p) {
    const auto n = samples_ms.size();
    auto i = static_cast<std::size_t>(std::ceil(p * static_cast<double>(n)));
    i = std::clamp<std::size_t>(i, 1, n);
    return samples_ms[i - 1];
  };
  s.p50_ms = rank(0.50);
  s.p90_ms = rank(0.90);
  s.p99_ms = rank(0.99);
  s.max_ms = samples_ms.back();
  return s;
}

core::Result<LatencyStats> measure_raw_dds_latency(const config::CommConfig& config, Topic like,
                                                   std::size_t payload_bytes, std::size_t count,
                                                   std::chrono::microseconds interval) {
  // Both ends live in this process; Participant::create switches Fast DDS's intra-process
  // shortcut off, so the samples take the transports (shared memory / UDP) as between robot
  // and server.
  // Secure: both ends run as the server identity, whose permissions cover the probe topics.
  const std::string identity(kServerIdentity);
  auto wp = Participant::create(config, "amr_latency_writer", identity);
  if (!wp) {
    return wp.error();
  }
  auto rp = Participant::create(config, "amr_latency_reader", identity);
  if (!rp) {
    return rp.error();
  }
  // One probe topic per measured topic, protected as that topic is (security.hpp).
  const std::string name = latency_probe_topic(like);
  auto wt = (*wp)->topic(name, dds::TypeSupport(new GuardedType<msg::Grid8PubSubType>()));
  auto rt = (*rp)->topic(name, dds::TypeSupport(new GuardedType<msg::Grid8PubSubType>()));
  if (!wt || !rt) {
    return core::make_error(core::ErrorCode::io_error, "cannot create the latency probe topic");
  }
  dds::DataWriterQos wq = writer_qos(like);
  dds::DataReaderQos rq = reader_qos(like);
  wq.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  rq.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  ProbeListener listener;
  dds::DataReader* reader = (*rp)->subscriber()->create_datareader(*rt, rq, &listener);
  dds::DataWriter* writer = (*wp)->publisher()->create_datawriter(*wt, wq);
  if (reader == nullptr || writer == nullptr) {
    return core::make_error(core::ErrorCode::io_error, "cannot create the latency probe pair");
  }
  auto cleanup = [&] {
    (*wp)->publisher()->delete_datawriter(writer);
    (*rp)->subscriber()->delete_datareader(reader);
  };
  const auto match_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  for (;;) {
    dds::PublicationMatchedStatus st;
    writer->get_publication_matched_status(st);
    if (st.current_count > 0) {
      break;
    }
    if (std::chrono::steady_clock::now() > match_deadline) {
      cleanup();
      return core::make_error(core::ErrorCode::timeout, "latency probe pair did not match in 5 s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let discovery settle
  msg::Grid8 m;
  m.geometry().width(static_cast<std::uint32_t>(std::max<std::size_t>(payload_bytes, 1)));
  m.geometry().height(1);
  m.geometry().resolution_m(0.05);
  m.data().assign(std::max<std::size_t>(payload_bytes, 1), 0x5A);
  // Warm up until one sample got through: with DDS Security the endpoints' keys are exchanged
  // after matching, and a sample sent before that is repaired later, which would be start-up
  // cost, not per-sample latency.
  m.version(kWarmUpVersion);
  const auto warm_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  for (;;) {
    m.stamp_ns(static_cast<std::uint64_t>(steady_ns()));
    writer->write(&m);
    std::unique_lock lock(listener.mutex);
    if (listener.cv.wait_for(lock, std::chrono::milliseconds(20),
                             [&] { return listener.warmed_up; }) ||
        std::chrono::steady_clock::now() > warm_deadline) {
      break;
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  for (std::size_t i = 0; i < count; ++i) {
    m.version(static_cast<std::uint32_t>(i));
    m.stamp_ns(static_cast<std::uint64_t>(steady_ns()));
    writer->write(&m);
    std::this_thread::sleep_for(interval);
  }
  {
    std::unique_lock lock(listener.mutex);
    listener.cv.wait_for(lock, std::chrono::seconds(5),
                         [&] { return listener.samples.size() >= count; });
  }
  cleanup();
  std::vector<double> samples;
  {
    std::lock_guard lock(listener.mutex);
    samples = listener.samples;
  }
  if (samples.empty()) {
    return core::make_error(core::ErrorCode::timeout, "no latency probe sample arrived");
  }
  return summarize_latency(std::move(samples));
}

}  // namespace amr::comm
