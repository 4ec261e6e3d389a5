#pragma once
// A ROS 2 user's view of the wire, built from nothing of the product: a Fast DDS participant
// made from a shipped XML profile, readers and writers of the ROS 2 types compiled from this
// folder's own IDL, what DDS discovery announces, a 2D lidar ray caster over a received
// OccupancyGrid, and the topic table of docs/ros2.md.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace amr::ros2_witness {

/// The QoS a ROS 2 tool would use for one topic (depth = keep-last depth).
struct Qos {
  bool reliable = true;
  bool transient_local = false;
  int depth = 10;
};

/// One writer or reader another participant announced.
struct Endpoint {
  std::string topic;
  std::string type;
  bool writer = false;
  bool reliable = false;
  bool transient_local = false;
  std::string participant;  ///< the announcing participant's name ("" if not yet known)
};

/// A participant created the way a ROS 2 user's is: load_XML_profiles_file(xml) and
/// create_participant_with_profile(domain, profile). Records every remote endpoint.
class Witness final : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  /// nullptr (and `error` says why) when the file does not load or the participant fails.
  static std::unique_ptr<Witness> create(const std::string& xml_file, const std::string& profile,
                                         int domain_id, std::string& error);
  ~Witness() override;
  Witness(const Witness&) = delete;
  Witness& operator=(const Witness&) = delete;

  eprosima::fastdds::dds::DomainParticipant* participant() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  /// The topic `name` of `type` (registered on first use), nullptr on failure.
  eprosima::fastdds::dds::Topic* topic(const std::string& name,
                                       eprosima::fastdds::dds::TypeSupport type);

  /// Every remote endpoint announced so far (newest state of each).
  std::vector<Endpoint> endpoints() const;

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* self,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant* self,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* self,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;

 private:
  Witness() = default;
  struct Record {
    Endpoint endpoint;
    std::string prefix;  ///< the participant's GUID prefix, as text
  };
  mutable std::mutex mutex_;
  std::map<std::string, Record> endpoints_;               // by endpoint GUID
  std::map<std::string, std::string> participant_names_;  // by GUID prefix
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

eprosima::fastdds::dds::DataReaderQos reader_qos(const Qos& q);
eprosima::fastdds::dds::DataWriterQos writer_qos(const Qos& q);

/// Keeps every sample of one topic (up to `keep`, oldest dropped) and wakes waiters.
template <typename T, typename PubSubType>
class Reader final : public eprosima::fastdds::dds::DataReaderListener {
 public:
  Reader(Witness& w, const std::string& dds_topic, const Qos& q, std::size_t keep = 64)
      : keep_(keep) {
    auto* t = w.topic(dds_topic, eprosima::fastdds::dds::TypeSupport(new PubSubType()));
    if (t != nullptr) {
      reader_ = w.subscriber()->create_datareader(t, reader_qos(q), this);
    }
    subscriber_ = w.subscriber();
  }
  ~Reader() override {
    if (reader_ != nullptr) {
      reader_->set_listener(nullptr);
      subscriber_->delete_datareader(reader_);
    }
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  bool ok() const { return reader_ != nullptr; }
  /// Called on Fast DDS's thread for each sample. Returns only when no earlier callback runs
  /// any more, so set_callback({}) makes what the old one captured safe to destroy.
  void set_callback(std::function<void(const T&)> cb) {
    std::lock_guard l(callback_mutex_);
    callback_ = std::move(cb);
  }
  std::size_t count() const {
    std::lock_guard l(mutex_);
    return count_;
  }
  std::optional<T> last() const {
    std::lock_guard l(mutex_);
    if (samples_.empty()) {
      return std::nullopt;
    }
    return samples_.back();
  }
  std::vector<T> all() const {
    std::lock_guard l(mutex_);
    return samples_;
  }
  /// Waits until a sample satisfying `pred` has arrived (counting those already here).
  std::optional<T> wait_for(std::chrono::milliseconds timeout,
                            const std::function<bool(const T&)>& pred = {}) {
    std::unique_lock l(mutex_);
    std::optional<T> found;
    cv_.wait_for(l, timeout, [&] {
      for (auto it = samples_.rbegin(); it != samples_.rend(); ++it) {
        if (!pred || pred(*it)) {
          found = *it;
          return true;
        }
      }
      return false;
    });
    return found;
  }

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    T sample;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) {
        continue;
      }
      {
        std::lock_guard l(mutex_);
        ++count_;
        samples_.push_back(sample);
        if (samples_.size() > keep_) {
          samples_.erase(samples_.begin());
        }
      }
      cv_.notify_all();
      std::lock_guard l(callback_mutex_);
      if (callback_) {
        callback_(sample);
      }
    }
  }

 private:
  std::size_t keep_;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<T> samples_;
  std::size_t count_ = 0;
  std::mutex callback_mutex_;
  std::function<void(const T&)> callback_;
};

/// Clears a reader's callback when it goes out of scope: declared after what the callback
/// captures, it is destroyed before that.
template <typename R>
class CallbackReset {
 public:
  explicit CallbackReset(R& reader) : reader_(reader) {}
  ~CallbackReset() { reader_.set_callback({}); }
  CallbackReset(const CallbackReset&) = delete;
  CallbackReset& operator=(const CallbackReset&) = delete;

 private:
  R& reader_;
};

template <typename T, typename PubSubType>
class Writer {
 public:
  Writer(Witness& w, const std::string& dds_topic, const Qos& q) : publisher_(w.publisher()) {
    auto* t = w.topic(dds_topic, eprosima::fastdds::dds::TypeSupport(new PubSubType()));
    if (t != nullptr) {
      writer_ = w.publisher()->create_datawriter(t, writer_qos(q));
    }
  }
  ~Writer() {
    if (writer_ != nullptr) {
      publisher_->delete_datawriter(writer_);
    }
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  bool ok() const { return writer_ != nullptr; }
  bool write(T& sample) { return writer_ != nullptr && writer_->write(&sample); }
  /// Number of matched readers.
  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus s;
    if (writer_ == nullptr ||
        writer_->get_publication_matched_status(s) != ReturnCode_t::RETCODE_OK) {
      return 0;
    }
    return s.current_count;
  }

 private:
  eprosima::fastdds::dds::Publisher* publisher_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

// --- the lidar ---------------------------------------------------------------------------

/// An occupancy grid as received (row-major from the bottom-left cell, as OccupancyGrid).
struct Grid {
  double resolution = 0.0;  ///< [m / cell]
  double origin_x = 0.0;    ///< [m] world x of cell (0, 0)'s outer corner
  double origin_y = 0.0;    ///< [m]
  int width = 0;
  int height = 0;
  std::vector<std::int8_t> data;
  /// True for a lethal cell (100) and for anything outside the grid.
  bool blocked(double x, double y) const;
};

/// [m] ranges of `rays` beams from (x, y, yaw) over `grid`, beam i at yaw + angle_min + i *
/// increment, up to range_max (range_max + 1 when nothing is hit: "no return", as drivers
/// report it beyond their range). Marches in quarter-cell steps, so a hit is at most a quarter
/// cell long.
std::vector<float> cast_rays(const Grid& grid, double x, double y, double yaw, double angle_min,
                             double increment, int rays, double range_max);

// --- docs/ros2.md ------------------------------------------------------------------------

/// One row of the topic table: `| ROS name | type | QoS | direction | when |`.
struct TableRow {
  std::string ros_name;   ///< "/map", "/amr_a/odom" (the example robot is amr_a)
  std::string type;       ///< "nav_msgs/msg/OccupancyGrid"
  std::string qos;        ///< "reliable, transient local, depth 1"
  std::string direction;  ///< "server -> ROS 2", "amrd -> ROS 2", "ROS 2 -> amrd"
  std::string when;
  /// DDS names under the ROS 2 mapping: "rt/map", "nav_msgs::msg::dds_::OccupancyGrid_".
  std::string dds_topic() const;
  std::string dds_type() const;
  bool reliable() const;
  bool transient_local() const;
  /// "server" or "amrd": the process that writes (-> ROS 2) or reads (ROS 2 ->) it.
  std::string process() const;
  bool written_by_process() const;
};

/// The rows of the first Markdown table whose header starts with "| ROS name |"; `error` says
/// what is wrong (no table, a row with another column count) and then nothing is returned.
std::vector<TableRow> parse_topic_table(const std::string& markdown, std::string& error);

/// "nav_msgs::msg::dds_::OccupancyGrid_": a type name in the ROS 2 mapping.
bool is_ros2_type_name(const std::string& dds_type);

}  // namespace amr::ros2_witness
