#include "ros2_witness.hpp"

#include <cmath>
#include <sstream>

#include <fastdds/rtps/builtin/data/ReaderProxyData.h>
#include <fastdds/rtps/builtin/data/WriterProxyData.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

namespace amr::ros2_witness {
namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

namespace {

std::string text_of(const rtps::GuidPrefix_t& p) {
  std::ostringstream s;
  s << p;
  return s.str();
}

std::string text_of(const rtps::GUID_t& g) {
  std::ostringstream s;
  s << g;
  return s.str();
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) {
    return {};
  }
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

/// The text between backticks if the cell is `code`, else the trimmed cell.
std::string cell_text(const std::string& cell) {
  std::string t = trim(cell);
  if (t.size() >= 2 && t.front() == '`' && t.back() == '`') {
    t = t.substr(1, t.size() - 2);
  }
  return t;
}

std::vector<std::string> split_row(const std::string& line) {
  std::vector<std::string> cells;
  std::string t = trim(line);
  if (t.empty() || t.front() != '|') {
    return cells;
  }
  t.erase(0, 1);
  if (!t.empty() && t.back() == '|') {
    t.pop_back();
  }
  // "\|" is a literal bar inside a cell (GitHub markdown), not a column break.
  std::string cell;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == '\\' && i + 1 < t.size() && t[i + 1] == '|') {
      cell.push_back('|');
      ++i;
    } else if (t[i] == '|') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell.push_back(t[i]);
    }
  }
  cells.push_back(cell);
  return cells;
}

bool contains(const std::string& s, const char* what) {
  return s.find(what) != std::string::npos;
}

/// What discovery says of a remote reader or writer (ReaderProxyData / WriterProxyData).
template <class Proxy>
Endpoint endpoint_of(const Proxy& p, bool writer) {
  Endpoint e;
  e.topic = p.topicName().to_string();
  e.type = p.typeName().to_string();
  e.writer = writer;
  e.reliable = p.m_qos.m_reliability.kind == dds::RELIABLE_RELIABILITY_QOS;
  e.transient_local = p.m_qos.m_durability.kind == dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  return e;
}

}  // namespace

std::unique_ptr<Witness> Witness::create(const std::string& xml_file, const std::string& profile,
                                         int domain_id, std::string& error) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(xml_file) != ReturnCode_t::RETCODE_OK) {
    error = "Fast DDS did not load " + xml_file;
    return nullptr;
  }
  std::unique_ptr<Witness> w(new Witness());
  // Discovery callbacks do not depend on the mask; none keeps data callbacks with the readers.
  w->participant_ = factory->create_participant_with_profile(
      static_cast<dds::DomainId_t>(domain_id), profile, w.get(), dds::StatusMask::none());
  if (w->participant_ == nullptr) {
    error = "no participant from profile " + profile + " of " + xml_file;
    return nullptr;
  }
  w->publisher_ = w->participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  w->subscriber_ = w->participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (w->publisher_ == nullptr || w->subscriber_ == nullptr) {
    error = "no publisher / subscriber";
    return nullptr;
  }
  return w;
}

Witness::~Witness() {
  if (participant_ != nullptr) {
    participant_->set_listener(nullptr);
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

dds::Topic* Witness::topic(const std::string& name, dds::TypeSupport type) {
  std::lock_guard l(mutex_);
  if (const auto it = topics_.find(name); it != topics_.end()) {
    return it->second;
  }
  const std::string type_name = type.get_type_name();
  if (participant_->find_type(type_name).empty() &&
      type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    return nullptr;
  }
  dds::Topic* t = participant_->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
  topics_[name] = t;
  return t;
}

std::vector<Endpoint> Witness::endpoints() const {
  std::lock_guard l(mutex_);
  std::vector<Endpoint> out;
  for (const auto& [guid, r] : endpoints_) {
    Endpoint e = r.endpoint;
    if (const auto it = participant_names_.find(r.prefix); it != participant_names_.end()) {
      e.participant = it->second;
    }
    out.push_back(e);
  }
  return out;
}

void Witness::on_participant_discovery(dds::DomainParticipant* /*self*/,
                                       rtps::ParticipantDiscoveryInfo&& info) {
  std::lock_guard l(mutex_);
  participant_names_[text_of(info.info.m_guid.guidPrefix)] =
      info.info.m_participantName.to_string();
}

void Witness::on_subscriber_discovery(dds::DomainParticipant* /*self*/,
                                      rtps::ReaderDiscoveryInfo&& info) {
  if (info.status != rtps::ReaderDiscoveryInfo::DISCOVERED_READER &&
      info.status != rtps::ReaderDiscoveryInfo::CHANGED_QOS_READER) {
    return;
  }
  const Record r{endpoint_of(info.info, false), text_of(info.info.guid().guidPrefix)};
  std::lock_guard l(mutex_);
  endpoints_[text_of(info.info.guid())] = r;
}

void Witness::on_publisher_discovery(dds::DomainParticipant* /*self*/,
                                     rtps::WriterDiscoveryInfo&& info) {
  if (info.status != rtps::WriterDiscoveryInfo::DISCOVERED_WRITER &&
      info.status != rtps::WriterDiscoveryInfo::CHANGED_QOS_WRITER) {
    return;
  }
  const Record r{endpoint_of(info.info, true), text_of(info.info.guid().guidPrefix)};
  std::lock_guard l(mutex_);
  endpoints_[text_of(info.info.guid())] = r;
}

dds::DataReaderQos reader_qos(const Qos& q) {
  dds::DataReaderQos r = dds::DATAREADER_QOS_DEFAULT;
  r.reliability().kind =
      q.reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  r.durability().kind =
      q.transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  r.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  r.history().depth = q.depth;
  // rmw_fastrtps: unbounded sequences need the payload to grow.
  r.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  return r;
}

dds::DataWriterQos writer_qos(const Qos& q) {
  dds::DataWriterQos w = dds::DATAWRITER_QOS_DEFAULT;
  w.reliability().kind =
      q.reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  w.durability().kind =
      q.transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  w.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  w.history().depth = q.depth;
  w.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  return w;
}

bool Grid::blocked(double x, double y) const {
  const double cx = std::floor((x - origin_x) / resolution);
  const double cy = std::floor((y - origin_y) / resolution);
  if (cx < 0 || cy < 0 || cx >= width || cy >= height) {
    return true;
  }
  const auto i =
      static_cast<std::size_t>(cy) * static_cast<std::size_t>(width) + static_cast<std::size_t>(cx);
  return data[i] == 100;
}

std::vector<float> cast_rays(const Grid& grid, double x, double y, double yaw, double angle_min,
                             double increment, int rays, double range_max) {
  std::vector<float> out(static_cast<std::size_t>(rays));
  const double step = grid.resolution / 4.0;
  for (int i = 0; i < rays; ++i) {
    const double a = yaw + angle_min + increment * i;
    const double dx = std::cos(a);
    const double dy = std::sin(a);
    double r = 0.0;
    bool hit = false;
    for (; r <= range_max; r += step) {
      if (grid.blocked(x + dx * r, y + dy * r)) {
        hit = true;
        break;
      }
    }
    out[static_cast<std::size_t>(i)] = static_cast<float>(hit ? r : range_max + 1.0);
  }
  return out;
}

std::string TableRow::dds_topic() const {
  std::string t = "rt";
  t.append(ros_name);
  return t;
}

std::string TableRow::dds_type() const {
  // pkg/msg/Type -> pkg::msg::dds_::Type_
  const auto first = type.find('/');
  const auto last = type.rfind('/');
  if (first == std::string::npos || last == first) {
    return type;
  }
  std::string t = type.substr(0, first);
  t.append("::").append(type.substr(first + 1, last - first - 1)).append("::dds_::");
  t.append(type.substr(last + 1)).append("_");
  return t;
}

bool TableRow::reliable() const {
  return !contains(qos, "best effort");
}
bool TableRow::transient_local() const {
  return contains(qos, "transient local");
}

std::string TableRow::process() const {
  return contains(direction, "server") ? "server" : "amrd";
}

bool TableRow::written_by_process() const {
  const auto arrow = direction.find("->");
  return arrow != std::string::npos && !contains(direction.substr(0, arrow), "ROS 2");
}

std::vector<TableRow> parse_topic_table(const std::string& markdown, std::string& error) {
  std::vector<TableRow> rows;
  std::istringstream in(markdown);
  std::string line;
  bool in_table = false;
  bool header_rule_seen = false;
  while (std::getline(in, line)) {
    const auto cells = split_row(line);
    if (!in_table) {
      if (!cells.empty() && cell_text(cells[0]) == "ROS name") {
        in_table = true;
        if (cells.size() != 5) {
          error = "the topic table's header has " + std::to_string(cells.size()) +
                  " columns, expected 5: " + line;
          return {};
        }
      }
      continue;
    }
    if (cells.empty()) {
      break;  // the table ends at the first line that is not a row
    }
    if (!header_rule_seen) {
      header_rule_seen = true;
      continue;
    }
    if (cells.size() != 5) {
      error = "a topic table row has " + std::to_string(cells.size()) + " columns: " + line;
      return {};
    }
    TableRow r{cell_text(cells[0]), cell_text(cells[1]), cell_text(cells[2]), cell_text(cells[3]),
               cell_text(cells[4])};
    // The arrow may be written as the Unicode one.
    if (const auto u = r.direction.find("\xe2\x86\x92"); u != std::string::npos) {
      r.direction.replace(u, 3, "->");
    }
    rows.push_back(r);
  }
  if (rows.empty()) {
    error = "no table with the header \"| ROS name | type | QoS | direction | when |\"";
  }
  return rows;
}

bool is_ros2_type_name(const std::string& dds_type) {
  const auto mid = dds_type.find("::msg::dds_::");
  return mid != std::string::npos && mid > 0 && !dds_type.empty() && dds_type.back() == '_';
}

}  // namespace amr::ros2_witness
