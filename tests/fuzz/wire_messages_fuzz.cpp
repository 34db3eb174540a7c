// libFuzzer target: the bytes a remote participant sends. The first byte picks a request type;
// the rest is its CDR payload, deserialised by the same bounded PubSubType the server's readers
// use (idl/dds/topics.hpp) and then checked by the wire layer (DecodeBatch, the history filter,
// the rollback slot) or, for replies a client receives, by its checks (ResultGet, summaries).
#include <cstdint>
#include <cstring>

#include "idl/dds/topics.hpp"
#include "idl/wire/wire.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

// Deserialises `size` bytes as the PubSubType's sample; false when Fast CDR refuses them.
template <class PubSub>
bool Deserialize(const std::uint8_t* data, std::size_t size, typename PubSub::type* sample) {
  PubSub type;
  SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  return type.deserialize(&payload, sample);
}

}  // namespace

// Fast CDR's deserialisation may throw (e.g. BadParamException for a bad encapsulation byte):
// the endpoint's guarded take (idl/dds/endpoint.hpp) catches any std::exception there and drops
// the sample, so for the bytes a std::exception is a refusal. The wire checks after it must
// refuse with std::invalid_argument (WireError is one): the server's handlers answer with that,
// and anything else would leave the client without a reply.
template <class PubSub, class Check>
void DecodeAndCheck(const std::uint8_t* data, std::size_t size, Check&& check) {
  using namespace colocate;
  typename PubSub::type sample;
  bool decoded = false;
  fuzz::Refusable([&] { decoded = Deserialize<PubSub>(data, size, &sample); });
  if (decoded) fuzz::Refusable<std::invalid_argument>([&] { check(sample); });
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace colocate;
  if (size < 1) return 0;
  const std::uint8_t which = data[0] % 4;
  ++data;
  --size;
  switch (which) {
    case 0:
      DecodeAndCheck<dds::IngestService::RequestType>(
          data, size, [](const MeasurementBatch& batch) { wire::DecodeBatch(batch); });
      break;
    case 1:
      DecodeAndCheck<dds::HistoryService::RequestType>(
          data, size, [](const HistoryRequest& request) { wire::FromWire(request); });
      break;
    case 2:
      DecodeAndCheck<dds::RollbackService::RequestType>(
          data, size, [](const RollbackRequest& request) { wire::SlotFromWire(request); });
      break;
    default:
      DecodeAndCheck<dds::ResultGetService::ReplyType>(
          data, size, [](const ResultGetReply& reply) { wire::FromWire(reply); });
      break;
  }
  return 0;
}
