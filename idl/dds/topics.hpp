#pragma once

#include <cstdint>
#include <exception>
#include <string>

#include <fastcdr/exceptions/Exception.h>

#include "idl/colocatePubSubTypes.h"
#include "idl/wire/wire.hpp"
#include "storage/names.hpp"

// Colocate's topic names and services. Request/reply services follow ROS 2's naming on Fast
// DDS: requests on `rq/<Service>Request`, replies on `rr/<Service>Reply`. Administration
// (history, activate, rollback) has services of its own, so access control can guard them.
namespace colocate::dds {

// State topics (StateWriterQos / StateReaderQos).
inline constexpr const char* kUserProfileTopic = "colocate/UserProfile";
inline constexpr const char* kDeviceStateTopic = "colocate/DeviceState";
inline constexpr const char* kServerStatusTopic = "colocate/ServerStatus";

// What a bounded type does with a payload above its bound.
enum class Oversized {
  // A default sample: no client id, which every server refuses and cannot answer (and logs).
  kEmptySample,
  // Dropped (deserialize returns false) before any listener sees it: what a client reads, where
  // a default sample would be taken for real (a profile of user "", an OK reply).
  kDropped,
};

// A type whose samples are refused by size before they are deserialised: a payload above
// kMaxBytes is never deserialised (kOversized says what becomes of it), so a crafted sequence
// length can make the deserialiser allocate at most about kMaxBytes elements (Fast CDR bounds a
// sequence's length by the bytes left), never the gigabytes the length field claims. A payload
// Fast CDR cannot read (the generated code catches only its NotEnoughMemoryException: a boolean
// byte of 7 throws BadParamException) or whose elements cannot be allocated is dropped too
// (deserialize returns false, and Fast DDS discards the sample): nothing thrown here reaches
// the reader's listener.
template <class Base, std::uint32_t kMaxBytes, Oversized kOversized = Oversized::kEmptySample>
class BoundedPubSubType : public Base {
 public:
  static constexpr std::uint32_t kMaxSerializedBytes = kMaxBytes;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    if (payload->length > kMaxBytes) {
      if constexpr (kOversized == Oversized::kDropped) {
        return false;
      } else {
        *static_cast<typename Base::type*>(data) = typename Base::type();
        return true;
      }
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

// The largest sample of each type a client reads, from the limits of what the server writes
// into it and of what the client's checks accept (idl/wire/wire.hpp, storage/names.hpp): a
// larger one could not be legitimate, so it is dropped before it is deserialised.
//   A string in CDR: a 4-byte length, at most 4 bytes of UTF-8 a character, a NUL, up to 3 bytes
//   of padding before the next field.
inline constexpr std::uint32_t CdrStringBytes(std::size_t max_chars) {
  return static_cast<std::uint32_t>(4 + 4 * max_chars + 1 + 3);
}
inline constexpr std::uint32_t kCdrNameBytes = CdrStringBytes(wire::kMaxWireNameChars);  // 264
inline constexpr std::uint32_t kCdrMessageBytes = CdrStringBytes(wire::kMaxWireMessageChars);
//   Every fixed-size part of one sample (numbers, arrays, enumerations, booleans, sequence
//   lengths, the encapsulation, padding): under 4 KiB in each type below; 16 KiB allowed.
inline constexpr std::uint32_t kCdrFixedBytes = 16u << 10;
//   A profile: user, application, workbench, 16 hotspots' tool names, the application lists
//   (each at most storage::kMaxApplications names), the predicted colocation's `missing` (a
//   message): about 0.54 MB.
inline constexpr std::uint32_t kMaxUserProfileBytes =
    (3 + 16 + 2 * static_cast<std::uint32_t>(storage::kMaxApplications)) * kCdrNameBytes +
    kCdrMessageBytes + kCdrFixedBytes;
//   A device state: the workbench and the tracker correction's nodes, 72 bytes each (six doubles,
//   support, a flag and its padding, the predicted error), at most storage::kMaxCorrectionNodes
//   (what the solver fits and the server publishes), and 64 region boxes of 48 bytes: about
//   8.6 MB.
inline constexpr std::uint32_t kCdrCorrectionNodeBytes = 72;
inline constexpr std::uint32_t kMaxDeviceStateBytes =
    static_cast<std::uint32_t>(storage::kMaxCorrectionNodes) * kCdrCorrectionNodeBytes + 64 * 48 +
    kCdrNameBytes + kCdrFixedBytes;
//   A server status: its id, workbench and version (names) and the database path (a path is at
//   most PATH_MAX, 4096 bytes).
inline constexpr std::uint32_t kMaxServerStatusBytes =
    3 * kCdrNameBytes + (4 + 4096 + 1 + 3) + kCdrFixedBytes;
//   An ingest ack: client id, session, message, 1,000 durable seqs and 1,000 rejections (each a
//   seq, a status and a message): about 4.1 MB.
inline constexpr std::uint32_t kMaxIngestAckBytes =
    2 * kCdrNameBytes + kCdrMessageBytes +
    static_cast<std::uint32_t>(wire::kMaxBatchSamples) * (8 + (8 + 4 + kCdrMessageBytes + 4)) +
    kCdrFixedBytes;
//   An activate or rollback reply: client id and message.
inline constexpr std::uint32_t kMaxAdminReplyBytes =
    kCdrNameBytes + kCdrMessageBytes + kCdrFixedBytes;
//   A solve reply: client id, message and lifecycle reason, 64 metrics (a name and a double),
//   64 warnings (messages) and the stored estimate (at most storage::kMaxJsonBytes).
inline constexpr std::uint32_t kMaxSolveReplyBytes =
    kCdrNameBytes + 2 * kCdrMessageBytes + 64 * (kCdrNameBytes + 8) + 64 * kCdrMessageBytes +
    static_cast<std::uint32_t>(storage::kMaxJsonBytes) + 8 + kCdrFixedBytes;
//   A result get reply and a history page: the largest a stored result makes, its estimate and
//   its uncertainty (each at most storage::kMaxJsonBytes) with its summary and 1,000 audit
//   entries (actor, action, reason), 4 MiB allowed for those. A history page carries no
//   estimate: its summaries' metrics and solver options are small objects the server writes
//   (a page whose options alone passed 64 MiB could not be sent whole either).
inline constexpr std::uint32_t kMaxResultReplyBytes =
    2 * static_cast<std::uint32_t>(storage::kMaxJsonBytes) +
    static_cast<std::uint32_t>(wire::kMaxAuditEntries) *
        (2 * kCdrMessageBytes + kCdrNameBytes + 32) +
    (4u << 20);
static_assert(kMaxUserProfileBytes < (1u << 20), "a profile is well under 1 MiB");
static_assert(kMaxResultReplyBytes > kMaxSolveReplyBytes, "a stored result's reply is larger");

// The types a client reads: oversized samples are dropped (a default profile or status would
// be taken for real, a default reply for an OK one). Every endpoint on these topics, the
// server's writers included, registers them (type_support.hpp: the first registration of a
// type name on a participant is the one its endpoints use).
using UserProfileType =
    BoundedPubSubType<UserProfilePubSubType, kMaxUserProfileBytes, Oversized::kDropped>;
using DeviceStateType =
    BoundedPubSubType<DeviceStatePubSubType, kMaxDeviceStateBytes, Oversized::kDropped>;
using ServerStatusType =
    BoundedPubSubType<ServerStatusPubSubType, kMaxServerStatusBytes, Oversized::kDropped>;

using AdminReplyType =
    BoundedPubSubType<AdminReplyPubSubType, kMaxAdminReplyBytes, Oversized::kDropped>;

// A service: its name and the generated PubSubTypes of its request and reply. Every request
// and reply type carries `request_id` (unsigned long long) and `client_id` (string).
template <class RequestPubSub, class ReplyPubSub>
struct ServiceTraits {
  using RequestType = RequestPubSub;
  using ReplyType = ReplyPubSub;
};

// Measurement ingest: a batch of one session's samples; the ack is sent once they are durable.
// Its request uses the measurement QoS class (KEEP_ALL, bounded, short heartbeat).
struct IngestService
    : ServiceTraits<
          BoundedPubSubType<MeasurementBatchPubSubType, kMaxBatchBytes>,
          BoundedPubSubType<IngestAckPubSubType, kMaxIngestAckBytes, Oversized::kDropped>> {
  static constexpr const char* kName = "Ingest";
};
struct SolveService
    : ServiceTraits<
          BoundedPubSubType<SolveRequestPubSubType, kMaxSolveRequestBytes>,
          BoundedPubSubType<SolveReplyPubSubType, kMaxSolveReplyBytes, Oversized::kDropped>> {
  static constexpr const char* kName = "Solve";
};
struct HistoryService
    : ServiceTraits<
          BoundedPubSubType<HistoryRequestPubSubType, kMaxAdminRequestBytes>,
          BoundedPubSubType<HistoryReplyPubSubType, kMaxResultReplyBytes, Oversized::kDropped>> {
  static constexpr const char* kName = "History";
};
struct ActivateService
    : ServiceTraits<BoundedPubSubType<ActivateRequestPubSubType, kMaxAdminRequestBytes>,
                    AdminReplyType> {
  static constexpr const char* kName = "Activate";
};
struct RollbackService
    : ServiceTraits<BoundedPubSubType<RollbackRequestPubSubType, kMaxAdminRequestBytes>,
                    AdminReplyType> {
  static constexpr const char* kName = "Rollback";
};

struct ResultGetService
    : ServiceTraits<
          BoundedPubSubType<ResultGetRequestPubSubType, kMaxAdminRequestBytes>,
          BoundedPubSubType<ResultGetReplyPubSubType, kMaxResultReplyBytes, Oversized::kDropped>> {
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
