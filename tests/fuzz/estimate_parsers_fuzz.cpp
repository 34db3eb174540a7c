// libFuzzer target: JSON text and the parsers of stored estimates and result files (MODEL.json
// and RESULT.json, EYE.json, the projector correction, the tracker calibration, poses, a PHANToM
// result's stored uncertainty with its entries' covariance).
#include <cstdint>

#include "idl/estimates/phantom_estimates.hpp"
#include "idl/estimates/registration_estimates.hpp"
#include "idl/estimates/tracker_estimates.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace colocate;
  // JSON text errors are nlohmann's parse_error; the parsers refuse with std::invalid_argument
  // or std::runtime_error (an unknown key), which the server's solves catch as std::exception
  // and turn into a refusal (server/solve/solve_support.cpp) and the commands into exit 1.
  // A finding is a crash, a sanitizer report, a hang or std::bad_alloc.
  estimates::Json json;
  try {
    json = estimates::Json::parse(fuzz::Text(data, size));
  } catch (const estimates::Json::exception&) {  // parse_error, and out_of_range for 1e999
    return 0;
  }
  using Refusal = std::exception;
  fuzz::Refusable<Refusal>([&] { estimates::ParsePhantomModel(json, "fuzz"); });
  fuzz::Refusable<Refusal>([&] { estimates::PhantomParametersFromJson(json, "fuzz"); });
  fuzz::Refusable<Refusal>([&] { estimates::EyeOffsetFromJson(json, "fuzz"); });
  fuzz::Refusable<Refusal>([&] { estimates::ProjectorCorrectionFromJson(json, "fuzz"); });
  fuzz::Refusable<Refusal>([&] { estimates::TrackerCalibrationFromJson(json, "fuzz"); });
  fuzz::Refusable<Refusal>([&] { estimates::PoseFromJson(json, "fuzz"); });
  fuzz::Refusable<Refusal>([&] { estimates::PhantomCovarianceFromUncertainty(json, "fuzz"); });
  fuzz::Refusable<Refusal>([&] { estimates::ScreenTableSensitivityFromUncertainty(json, "fuzz"); });
  return 0;
}
