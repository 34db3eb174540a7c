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

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace colocate;
  if (size < 1) return 0;
  const std::uint8_t which = data[0] % 4;
  ++data;
  --size;
  // The server's handlers catch std::invalid_argument (WireError is one) and answer with it;
  // anything else would leave the client without a reply.
  fuzz::Refusable<std::invalid_argument>([&] {
    switch (which) {
      case 0: {
        MeasurementBatch batch;
        if (Deserialize<dds::IngestService::RequestType>(data, size, &batch)) {
          wire::DecodeBatch(batch);
        }
        break;
      }
      case 1: {
        HistoryRequest request;
        if (Deserialize<dds::HistoryService::RequestType>(data, size, &request)) {
          wire::FromWire(request);
        }
        break;
      }
      case 2: {
        RollbackRequest request;
        if (Deserialize<dds::RollbackService::RequestType>(data, size, &request)) {
          wire::SlotFromWire(request);
        }
        break;
      }
      default: {
        ResultGetReply reply;
        if (Deserialize<dds::ResultGetService::ReplyType>(data, size, &reply)) {
          wire::FromWire(reply);
        }
        break;
      }
    }
  });
  return 0;
}
