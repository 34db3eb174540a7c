// libFuzzer target: the bytes a remote participant sends. The first byte picks a message type;
// the rest is its CDR payload, deserialised by the same bounded PubSubType the readers use
// (idl/dds/topics.hpp) and then checked as its receiver checks it: the server's wire checks
// (DecodeBatch, the history filter, the rollback slot, the activate request, the solve request
// and its options_json as the solves parse it), or a client's (ResultGet, summaries, the
// published profile and device state).
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include "clients/lib/device_calibration.hpp"
#include "clients/lib/profile.hpp"
#include "idl/dds/topics.hpp"
#include "idl/wire/wire.hpp"
#include "server/solve/solve_request.hpp"
#include "server/solve/solve_support.hpp"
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

// options_json as the solves read it (server/solve/solve_support.hpp): parsed with the keys of
// several kinds known, then each accessor and the noise model, each refusal a SolveFailure.
void ParseOptions(const std::string& text) {
  using colocate::server::solve_detail::JobOptions;
  using colocate::server::solve_detail::SolveFailure;
  std::optional<JobOptions> options;
  colocate::fuzz::Refusable<SolveFailure>([&] {
    options.emplace(text, std::initializer_list<std::string_view>{
                              "spacing_mm", "smoothing", "holdout_every", "tool", "left_handed",
                              "p_origin_mm", "margin_mm", "noise"});
  });
  if (!options) return;
  using colocate::fuzz::Refusable;
  Refusable<SolveFailure>([&] { options->Positive("spacing_mm", 20.0); });
  Refusable<SolveFailure>([&] { options->Number("smoothing", 1.0); });
  Refusable<SolveFailure>([&] { options->Integer("holdout_every", 0, 0); });
  Refusable<SolveFailure>([&] { options->String("tool", "stylus"); });
  Refusable<SolveFailure>([&] { options->Bool("left_handed", false); });
  Refusable<SolveFailure>([&] { options->Vector3("p_origin_mm"); });
  Refusable<SolveFailure>([&] { options->OptionalNumber("margin_mm"); });
  Refusable<SolveFailure>([&] {
    // A job without a workbench model: the defaults are the base.
    colocate::server::solve_detail::NoiseToJson(colocate::server::solve_detail::ParseNoise(
        colocate::server::solve_detail::ResolvedJob{}, *options));
  });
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
  const std::uint8_t which = data[0] % 8;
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
    case 3:
      DecodeAndCheck<dds::ResultGetService::ReplyType>(
          data, size, [](const ResultGetReply& reply) { wire::FromWire(reply); });
      break;
    case 4:
      DecodeAndCheck<dds::SolveService::RequestType>(data, size, [](const SolveRequest& request) {
        server::DecodeSolveRequest(request, "bench");
        // Only a request that passed its checks reaches a solve's option parsing.
        ParseOptions(request.options_json());
      });
      break;
    case 5:
      DecodeAndCheck<dds::ActivateService::RequestType>(
          data, size, [](const ActivateRequest& request) { wire::ResultIdFromWire(request); });
      break;
    case 6:
      DecodeAndCheck<dds::UserProfileType>(
          data, size, [](const UserProfile& profile) { client::DecodeProfile(profile); });
      break;
    default:
      DecodeAndCheck<dds::DeviceStateType>(
          data, size, [](const DeviceState& state) { client::DecodeDeviceState(state); });
      break;
  }
  return 0;
}
