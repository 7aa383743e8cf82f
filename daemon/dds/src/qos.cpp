// qos.cpp — QoS per topic (docs/dds.md "QoS per topic").
#include "gpt/dds/qos.hpp"

namespace gpt::dds {

dds_qos_t* make_qos(TopicId t, bool reader) {
  dds_qos_t* q = dds_create_qos();
  switch (t) {
    case TopicId::kTelemetry:
      // Best-effort keep-last: a slow subscriber never slows the publisher.
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, reader ? kTelemetryReaderDepth : 1);
      break;
    case TopicId::kEvents:
      // Reliable, transient-local, bounded: a late joiner sees recent history.
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      // The writer keeps as many as a reader does: a reliable keep-last
      // writer drops what a slow reader has not acknowledged beyond its depth,
      // and an acknowledgement must never be lost that way under a burst.
      // Late joiners still get kEventsDepth (durability service below).
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, kEventsReaderDepth);
      // Cyclone keeps a transient-local writer's history for late joiners per
      // the durability-service history (default keep-last 1): set it too.
      dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, kEventsDepth, DDS_LENGTH_UNLIMITED,
                                  DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
      break;
    case TopicId::kCommands:
    case TopicId::kStop:
      // Reliable keep-all with a bounded reader queue: no command is lost
      // silently (each gets an answer); a flooding sender is slowed down by
      // flow control (its dds_write blocks up to 1 s), never the daemon.
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
      if (reader) dds_qset_resource_limits(q, kCommandsDepth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
      break;
    case TopicId::kStatus:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, 1, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                  DDS_LENGTH_UNLIMITED);
      break;
  }
  return q;
}

const dds_topic_descriptor_t* descriptor(TopicId t) noexcept {
  switch (t) {
    case TopicId::kTelemetry: return &gpt_dds_Telemetry_desc;
    case TopicId::kEvents: return &gpt_dds_Event_desc;
    case TopicId::kCommands:
    case TopicId::kStop: return &gpt_dds_Command_desc;
    case TopicId::kStatus: return &gpt_dds_Status_desc;
  }
  return nullptr;
}

const char* topic_name(TopicId t) noexcept {
  switch (t) {
    case TopicId::kTelemetry: return kTelemetryTopic;
    case TopicId::kEvents: return kEventsTopic;
    case TopicId::kCommands: return kCommandsTopic;
    case TopicId::kStop: return kStopTopic;
    case TopicId::kStatus: return kStatusTopic;
  }
  return "";
}

dds_entity_t create_topic(dds_entity_t participant, TopicId t) {
  dds_qos_t* q = make_qos(t, false);
  const dds_entity_t tp = dds_create_topic(participant, descriptor(t), topic_name(t), q, nullptr);
  dds_delete_qos(q);
  return check(tp, "dds_create_topic");
}

dds_entity_t create_writer(dds_entity_t participant, dds_entity_t topic, TopicId t) {
  dds_qos_t* q = make_qos(t, false);
  const dds_entity_t w = dds_create_writer(participant, topic, q, nullptr);
  dds_delete_qos(q);
  return check(w, "dds_create_writer");
}

dds_entity_t create_reader(dds_entity_t participant, dds_entity_t topic, TopicId t) {
  dds_qos_t* q = make_qos(t, true);
  const dds_entity_t r = dds_create_reader(participant, topic, q, nullptr);
  dds_delete_qos(q);
  return check(r, "dds_create_reader");
}

}  // namespace gpt::dds
