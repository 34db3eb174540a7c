#pragma once

#include <string>

#include "idl/colocatePubSubTypes.h"

// Colocate's topic names and services. Request/reply services follow ROS 2's naming on Fast
// DDS: requests on `rq/<Service>Request`, replies on `rr/<Service>Reply`. Administration
// (history, activate, rollback) has services of its own, so access control can guard them.
namespace colocate::dds {

// State topics (StateWriterQos / StateReaderQos).
inline constexpr const char* kUserProfileTopic = "colocate/UserProfile";
inline constexpr const char* kDeviceStateTopic = "colocate/DeviceState";
inline constexpr const char* kServerStatusTopic = "colocate/ServerStatus";

// A service: its name and the generated PubSubTypes of its request and reply. Every request
// and reply type carries `request_id` (unsigned long long) and `client_id` (string).
template <class RequestPubSub, class ReplyPubSub>
struct ServiceTraits {
  using RequestType = RequestPubSub;
  using ReplyType = ReplyPubSub;
};

// Measurement ingest: a batch of one session's samples; the ack is sent once they are durable.
// Its request uses the measurement QoS class (KEEP_ALL, bounded, short heartbeat).
struct IngestService : ServiceTraits<MeasurementBatchPubSubType, IngestAckPubSubType> {
  static constexpr const char* kName = "Ingest";
};
struct SolveService : ServiceTraits<SolveRequestPubSubType, SolveReplyPubSubType> {
  static constexpr const char* kName = "Solve";
};
struct HistoryService : ServiceTraits<HistoryRequestPubSubType, HistoryReplyPubSubType> {
  static constexpr const char* kName = "History";
};
struct ActivateService : ServiceTraits<ActivateRequestPubSubType, AdminReplyPubSubType> {
  static constexpr const char* kName = "Activate";
};
struct RollbackService : ServiceTraits<RollbackRequestPubSubType, AdminReplyPubSubType> {
  static constexpr const char* kName = "Rollback";
};

struct ResultGetService : ServiceTraits<ResultGetRequestPubSubType, ResultGetReplyPubSubType> {
  static constexpr const char* kName = "ResultGet";
};

template <class Service>
std::string RequestTopicName() {
  return std::string("rq/") + Service::kName + "Request";
}
template <class Service>
std::string ReplyTopicName() {
  return std::string("rr/") + Service::kName + "Reply";
}

}  // namespace colocate::dds
