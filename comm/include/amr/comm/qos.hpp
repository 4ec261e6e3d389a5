#pragma once

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "amr/comm/topics.hpp"
#include "amr/core/clock.hpp"

namespace amr::comm {

/// The QoS table of DESIGN.md, as values (tested) and as Fast DDS QoS (below).
struct TopicQosSpec {
  bool reliable = true;
  bool transient_local = false;
  int depth = 1;  ///< keep-last depth
  /// Keep-last depth of the writer when it differs (0: `depth`). A best-effort writer resends
  /// nothing, so its history only costs memory: every slot is pre-sized to the type's bound.
  int writer_depth = 0;
  /// [ns] writer liveliness lease (automatic liveliness); 0 = infinite.
  core::Nanoseconds liveliness_lease{0};
  /// Large payloads (grids): asynchronous publishing (fragments sent by a flow thread) and
  /// history buffers that grow to the sample size instead of being pre-sized to a bound.
  bool large = false;
};

/// [ns] the lease after which a silent robot's pose writer counts as lost.
inline constexpr core::Nanoseconds kPoseLivelinessLease{core::from_seconds(1.0)};

TopicQosSpec topic_qos(Topic topic);
eprosima::fastdds::dds::DataWriterQos writer_qos(Topic topic);
eprosima::fastdds::dds::DataReaderQos reader_qos(Topic topic);

}  // namespace amr::comm
