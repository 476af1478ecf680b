// topics.hpp: the named QoS profiles and the binding of every phm.idl type to its topic.
//
// One place decides how each topic behaves on the bus (docs/topics.md explains why):
//  - kStream  (phase currents, features, anomaly, RUL): reliable, transient-local, KEEP_ALL on the
//    writer so live readers lose nothing, and a durability-service depth so that a late joiner (a
//    restarted service, a dashboard) gets the recent samples of every actuator (depths below).
//  - kCommand (test commands): reliable, KEEP_ALL. The simulators read them volatile: a command is for
//    who is there now. The writer is transient-local with the stream replay depth per surface, so that
//    phm-prognostics, which reads the segments flown (the exposure model), gets the commands it missed
//    while it was down (command_log_reader).
//  - kLockstep (force exchange): reliable, volatile, KEEP_ALL: every step matters and none is stale.
//  - kStatus (heartbeats): reliable, transient-local, last sample per key. Ground truth (phm_sim_truth) is
//    a record of every test, so it has the stream profile (below), not this one.
#pragma once

#include "phm.h"
#include "phm/common/dds.hpp"

#include <chrono>

namespace phm::dds {

namespace qos {

// How many samples per actuator a transient-local stream topic replays to a late joiner, such as a
// service restarted after a crash: it must cover what the service had received but not processed
// when it died. Features, detections and estimates are small (about 150 B), so a deep replay costs
// little; an acquisition window is about 180 kB, so its replay is shallower.
inline constexpr int32_t kReplayDepth = 1024;
inline constexpr int32_t kWindowReplayDepth = 32;

inline Qos stream_writer(int32_t depth) {
  Qos q;
  q.reliable(std::chrono::milliseconds(2000)).transient_local().keep_all().durability_service_keep_last(depth);
  return q;
}
inline Qos stream_writer() { return stream_writer(kReplayDepth); }
inline Qos window_writer() { return stream_writer(kWindowReplayDepth); }
// A processing service reads every sample of a stream.
inline Qos stream_reader() {
  Qos q;
  q.reliable().transient_local().keep_all();
  return q;
}
// A dashboard wants only the newest sample of every actuator.
inline Qos latest_reader() {
  Qos q;
  q.reliable().transient_local().keep_last(1);
  return q;
}
inline Qos command() {
  Qos q;
  q.reliable().volatile_durability().keep_all();
  return q;
}
inline Qos command_writer() { return stream_writer(kReplayDepth); }
// phm-prognostics: every command, with the writer's replay after a restart.
inline Qos command_log_reader() { return stream_reader(); }
inline Qos lockstep() {
  Qos q;
  q.reliable().volatile_durability().keep_all();
  return q;
}
inline Qos status_writer() {
  Qos q;
  q.reliable().transient_local().keep_last(1).durability_service_keep_last(1);
  return q;
}
inline Qos status_reader() {
  Qos q;
  q.reliable().transient_local().keep_last(1);
  return q;
}

}  // namespace qos

#define PHM_TOPIC(CType, TopicName, TopicQos, WriterQos, ReaderQos)             \
  template <>                                                                   \
  struct TopicTraits<CType> {                                                   \
    static constexpr const char* kName = TopicName;                             \
    static const dds_topic_descriptor_t* descriptor() { return &CType##_desc; } \
    static Qos qos() { return TopicQos(); }                                     \
    static Qos writer_qos() { return WriterQos(); }                             \
    static Qos reader_qos() { return ReaderQos(); }                             \
  };

// The topic QoS is the writer's (Cyclone uses it as the default for both ends).
PHM_TOPIC(phm_TestCommand, "phm_test_command", qos::command_writer, qos::command_writer, qos::command)
PHM_TOPIC(phm_PhaseCurrentWindow, "phm_phase_currents", qos::window_writer, qos::window_writer, qos::stream_reader)
PHM_TOPIC(phm_ForceSample, "phm_force", qos::lockstep, qos::lockstep, qos::lockstep)
PHM_TOPIC(phm_FeatureSample, "phm_feature", qos::stream_writer, qos::stream_writer, qos::stream_reader)
PHM_TOPIC(phm_AnomalyStatus, "phm_anomaly", qos::stream_writer, qos::stream_writer, qos::stream_reader)
PHM_TOPIC(phm_RulEstimate, "phm_rul", qos::stream_writer, qos::stream_writer, qos::stream_reader)
PHM_TOPIC(phm_ServiceStatus, "phm_service_status", qos::status_writer, qos::status_writer, qos::status_reader)
PHM_TOPIC(phm_SimTruth, "phm_sim_truth", qos::stream_writer, qos::stream_writer, qos::stream_reader)

#undef PHM_TOPIC

}  // namespace phm::dds
