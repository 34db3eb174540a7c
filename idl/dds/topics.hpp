#pragma once

#include <cstdint>
#include <exception>
#include <string>

#include <fastcdr/exceptions/Exception.h>

#include "idl/colocatePubSubTypes.h"

// Colocate's topic names and services. Request/reply services follow ROS 2's naming on Fast
// DDS: requests on `rq/<Service>Request`, replies on `rr/<Service>Reply`. Administration
// (history, activate, rollback) has services of its own, so access control can guard them.
namespace colocate::dds {

// State topics (StateWriterQos / StateReaderQos).
inline constexpr const char* kUserProfileTopic = "colocate/UserProfile";
inline constexpr const char* kDeviceStateTopic = "colocate/DeviceState";
inline constexpr const char* kServerStatusTopic = "colocate/ServerStatus";

// A request type whose samples are refused by size before they are deserialised: a payload
// above kMaxBytes becomes a default sample (no client id, which every server refuses and cannot
// answer), so a crafted sequence length can make the deserialiser allocate at most about
// kMaxBytes elements (Fast CDR bounds a sequence's length by the bytes left), never the
// gigabytes the length field claims. A payload Fast CDR cannot read (the generated code
// catches only its NotEnoughMemoryException: a boolean byte of 7 throws BadParamException) or
// whose elements cannot be allocated is dropped too (deserialize returns false, and Fast DDS
// discards the sample): nothing thrown here reaches the reader's listener.
template <class Base, std::uint32_t kMaxBytes>
class BoundedPubSubType : public Base {
 public:
  static constexpr std::uint32_t kMaxSerializedBytes = kMaxBytes;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    if (payload->length > kMaxBytes) {
      *static_cast<typename Base::type*>(data) = typename Base::type();
      return true;
    }
    try {
      return Base::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    } catch (const std::exception&) {  // std::bad_alloc, std::length_error
      return false;
    }
  }
};

// The largest request each service takes: a full batch (1,000 samples of the widest kind) is
// about 0.25 MiB, a solve request at most two 1 MiB JSON texts; the admin requests are small.
inline constexpr std::uint32_t kMaxBatchBytes = 1u << 20;
inline constexpr std::uint32_t kMaxSolveRequestBytes = 3u << 20;
inline constexpr std::uint32_t kMaxAdminRequestBytes = 64u << 10;

// A service: its name and the generated PubSubTypes of its request and reply. Every request
// and reply type carries `request_id` (unsigned long long) and `client_id` (string).
template <class RequestPubSub, class ReplyPubSub>
struct ServiceTraits {
  using RequestType = RequestPubSub;
  using ReplyType = ReplyPubSub;
};

// Measurement ingest: a batch of one session's samples; the ack is sent once they are durable.
// Its request uses the measurement QoS class (KEEP_ALL, bounded, short heartbeat).
struct IngestService : ServiceTraits<BoundedPubSubType<MeasurementBatchPubSubType, kMaxBatchBytes>,
                                     IngestAckPubSubType> {
  static constexpr const char* kName = "Ingest";
};
struct SolveService
    : ServiceTraits<BoundedPubSubType<SolveRequestPubSubType, kMaxSolveRequestBytes>,
                    SolveReplyPubSubType> {
  static constexpr const char* kName = "Solve";
};
struct HistoryService
    : ServiceTraits<BoundedPubSubType<HistoryRequestPubSubType, kMaxAdminRequestBytes>,
                    HistoryReplyPubSubType> {
  static constexpr const char* kName = "History";
};
struct ActivateService
    : ServiceTraits<BoundedPubSubType<ActivateRequestPubSubType, kMaxAdminRequestBytes>,
                    AdminReplyPubSubType> {
  static constexpr const char* kName = "Activate";
};
struct RollbackService
    : ServiceTraits<BoundedPubSubType<RollbackRequestPubSubType, kMaxAdminRequestBytes>,
                    AdminReplyPubSubType> {
  static constexpr const char* kName = "Rollback";
};

struct ResultGetService
    : ServiceTraits<BoundedPubSubType<ResultGetRequestPubSubType, kMaxAdminRequestBytes>,
                    ResultGetReplyPubSubType> {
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
