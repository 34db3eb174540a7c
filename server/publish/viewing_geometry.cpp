#include "server/publish/viewing_geometry.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "calib/geometry/rotation.hpp"
#include "idl/estimates/estimate_json.hpp"

namespace colocate::server {
namespace {

[[noreturn]] void Fail(const std::string& key, const std::string& reason) {
  throw std::invalid_argument(key + ": " + reason);
}

double Number(const estimates::Json& value, const std::string& key) {
  if (!value.is_number() || !std::isfinite(value.get<double>())) {
    Fail(key, "expected a finite number");
  }
  return value.get<double>();
}

Eigen::Vector3d Vector3(const estimates::Json& value, const std::string& key) {
  if (!value.is_array() || value.size() != 3) Fail(key, "expected [x, y, z] in mm");
  return {Number(value[0], key + "[0]"), Number(value[1], key + "[1]"),
          Number(value[2], key + "[2]")};
}

}  // namespace

calib::ColocationGeometry ParseViewingGeometry(const std::string& json_text) {
  estimates::Json j;
  try {
    j = estimates::Json::parse(json_text);
  } catch (const std::exception& e) {
    Fail("(file)", std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) Fail("(file)", "expected a JSON object of viewing-geometry keys");
  calib::ColocationGeometry g;
  for (const auto& item : j.items()) {
    const std::string& key = item.key();
    const estimates::Json& value = item.value();
    if (key == "p_screen_head_mm") {
      g.p_screen_head_mm = Vector3(value, key);
    } else if (key == "head_half_extent_mm") {
      g.head_half_extent_mm = Vector3(value, key);
    } else if (key == "head_tilt_deg") {
      const double deg = Number(value, key);
      if (!(deg >= 0.0 && deg < 90.0)) {
        Fail(key, "must be in [0, 90) degrees, got " + std::to_string(deg));
      }
      g.head_tilt_rad = calib::DegToRad(deg);
    } else if (key == "p_screen_tip_mm") {
      g.p_screen_tip_mm = Vector3(value, key);
    } else if (key == "tip_half_extent_mm") {
      g.tip_half_extent_mm = Vector3(value, key);
    } else if (key == "samples") {
      if (!value.is_number_integer()) Fail(key, "expected an integer");
      const auto n = value.get<long long>();
      if (n < 10 || n > 1000000) {
        Fail(key, "must be in [10, 1000000], got " + std::to_string(n));
      }
      g.samples = static_cast<int>(n);
    } else {
      Fail(key,
           "unknown key (known: p_screen_head_mm, head_half_extent_mm, head_tilt_deg, "
           "p_screen_tip_mm, tip_half_extent_mm, samples)");
    }
  }
  std::string why;  // the struct's fields are the file's keys (the tilt is checked above)
  if (!g.IsValid(&why)) throw std::invalid_argument(why);
  return g;
}

calib::ColocationGeometry LoadViewingGeometry(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return ParseViewingGeometry(text.str());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

}  // namespace colocate::server
