#include "server/solve/noise_model_file.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>
#include <utility>

#include "calib/geometry/rotation.hpp"

namespace colocate::server {
namespace {

constexpr std::size_t kMaxNoiseModelFileBytes = 64 * 1024;

struct Field {
  const char* key;
  double calib::NoiseModel::*member;
  bool degrees;  // given in degrees, held in radians
};

constexpr Field kFields[] = {
    {"tracker_position_mm", &calib::NoiseModel::tracker_position_mm, false},
    {"tracker_orientation_deg", &calib::NoiseModel::tracker_orientation_rad, true},
    {"phantom_tip_mm", &calib::NoiseModel::phantom_tip_mm, false},
    {"tip_placement_mm", &calib::NoiseModel::tip_placement_mm, false},
    {"grid_placement_mm", &calib::NoiseModel::grid_placement_mm, false},
    {"marker_mm", &calib::NoiseModel::marker_mm, false},
    {"alignment_angle_deg", &calib::NoiseModel::alignment_angle_rad, true},
    {"residual_distortion_mm", &calib::NoiseModel::residual_distortion_mm, false},
};

}  // namespace

calib::NoiseModel NoiseModelFromJson(const estimates::Json& j, const calib::NoiseModel& base,
                                     const std::string& where, const std::string& key_prefix) {
  if (!j.is_object()) {
    throw std::invalid_argument(where + ": expected an object of per-axis standard deviations");
  }
  calib::NoiseModel noise = base;
  for (const auto& item : j.items()) {
    const Field* field = nullptr;
    for (const Field& f : kFields) {
      if (item.key() == f.key) field = &f;
    }
    if (field == nullptr) {
      throw std::invalid_argument(key_prefix + item.key() +
                                  ": unknown key (known: tracker_position_mm, "
                                  "tracker_orientation_deg, phantom_tip_mm, tip_placement_mm, "
                                  "grid_placement_mm, marker_mm, alignment_angle_deg, "
                                  "residual_distortion_mm)");
    }
    if (!item.value().is_number() || !std::isfinite(item.value().get<double>()) ||
        item.value().get<double>() < 0.0) {
      throw std::invalid_argument(key_prefix + item.key() + ": expected a finite number >= 0");
    }
    const double value = item.value().get<double>();
    noise.*(field->member) = field->degrees ? calib::DegToRad(value) : value;
  }
  std::string why;
  if (!noise.IsValid(&why)) throw std::invalid_argument(where + ": " + why);
  return noise;
}

estimates::Json NoiseModelToJson(const calib::NoiseModel& noise) {
  estimates::Json j = estimates::Json::object();
  for (const Field& f : kFields) {
    j[f.key] = f.degrees ? calib::RadToDeg(noise.*(f.member)) : noise.*(f.member);
  }
  return j;
}

calib::NoiseModel LoadNoiseModel(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot be read");
  std::string text(kMaxNoiseModelFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (in.bad()) throw std::invalid_argument(path + ": cannot be read");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxNoiseModelFileBytes) {
    throw std::invalid_argument(path + ": larger than " +
                                std::to_string(kMaxNoiseModelFileBytes / 1024) +
                                " KiB: not a noise model");
  }
  estimates::Json j;
  try {
    j = estimates::Json::parse(text);
  } catch (const estimates::Json::exception& e) {
    throw std::invalid_argument(path + ": not JSON: " + e.what());
  }
  return NoiseModelFromJson(j, calib::NoiseModel{}, path, path + ": ");
}

}  // namespace colocate::server
