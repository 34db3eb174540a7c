// The predicted colocation error a profile carries (issue 12), from the stored results the
// profile lists: every stage's declared uncertainty (calib/visual/colocation_prediction.hpp).
#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "calib/geometry/rotation.hpp"
#include "calib/visual/colocation_prediction.hpp"
#include "server/publish/estimate_parsing.hpp"
#include "server/publish/state_messages.hpp"
#include "storage/names.hpp"

namespace colocate::server {
namespace {

const storage::ResultRecord* Find(const storage::Profile& profile, storage::ResultKind kind) {
  for (const storage::ProfileEntry& entry : profile.entries) {
    if (entry.result.slot.kind == kind) return &entry.result;
  }
  return nullptr;
}

// "result 7 (tracker) metrics.heldout_position_rms_mm": where a figure was looked for.
std::string Where(const storage::ResultRecord& record, const std::string& part,
                  const std::string& key) {
  return "result " + std::to_string(record.id) + " (" + storage::ToString(record.slot.kind) + ") " +
         part + "." + key;
}

// A stored figure that must be finite and >= 0; throws std::runtime_error naming it otherwise.
double Figure(const storage::Json& json, const std::string& key, const std::string& where) {
  if (!json.is_object() || !json.contains(key) || !json.at(key).is_number()) {
    throw std::runtime_error(where + " is not stored");
  }
  const double value = json.at(key).get<double>();
  if (!std::isfinite(value) || value < 0.0) {
    throw std::runtime_error(where + " is " + std::to_string(value) + ", not a finite figure >= 0");
  }
  return value;
}

Eigen::Vector3d Vector(const storage::Json& json, const std::string& key,
                       const std::string& where) {
  if (!json.is_object() || !json.contains(key) || !json.at(key).is_array() ||
      json.at(key).size() != 3) {
    throw std::runtime_error(where + " is not stored as three numbers");
  }
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!json.at(key).at(i).is_number()) throw std::runtime_error(where + " holds a non-number");
    v[i] = json.at(key).at(i).get<double>();
  }
  if (!v.allFinite()) throw std::runtime_error(where + " is not finite");
  return v;
}

const storage::ResultRecord& Need(const storage::Profile& profile, storage::ResultKind kind) {
  const storage::ResultRecord* record = Find(profile, kind);
  if (record == nullptr) {
    throw std::runtime_error(std::string("no active ") + storage::ToString(kind) + " result");
  }
  return *record;
}

calib::ChainUncertainty UncertaintyOf(const storage::Profile& profile, const UserProfile& msg) {
  if (!msg.left_eye().present() || !msg.right_eye().present()) {
    throw std::runtime_error("both eyes must be calibrated");
  }
  calib::ChainUncertainty u;
  const storage::ResultRecord& phantom = Need(profile, storage::ResultKind::kPhantom);
  const storage::Json acceptance =
      phantom.metrics.is_object() ? phantom.metrics.value("acceptance", storage::Json::object())
                                  : storage::Json::object();
  u.phantom_tip_mm =
      Figure(acceptance, "tip_std_dev_mm", Where(phantom, "metrics", "acceptance.tip_std_dev_mm"));

  const storage::ResultRecord& screen = Need(profile, storage::ResultKind::kScreen);
  u.screen_rotation_rad =
      Vector(screen.uncertainty, "rotation_deg", Where(screen, "uncertainty", "rotation_deg")) *
      (calib::kPi / 180.0);
  u.screen_translation_mm =
      Vector(screen.uncertainty, "translation_mm", Where(screen, "uncertainty", "translation_mm"));
  u.p_screen_phantom_mm =
      Vector(screen.estimate, "translation_mm", Where(screen, "estimate", "translation_mm"));

  // The head's error as a corrected reading shows it held out (never the in-sample fit, which a
  // table can drive to zero); its orientation from the fit (a small term: 0.15 degrees over
  // the eyes' 60 mm lever is 0.16 mm).
  const storage::ResultRecord& tracker = Need(profile, storage::ResultKind::kTracker);
  u.head_position_mm = Figure(tracker.metrics, "heldout_position_rms_mm",
                              Where(tracker, "metrics", "heldout_position_rms_mm"));
  u.head_orientation_rad = Figure(tracker.metrics, "fit_after_orientation_rms_deg",
                                  Where(tracker, "metrics", "fit_after_orientation_rms_deg")) *
                           (calib::kPi / 180.0) / std::sqrt(3.0);

  const storage::ResultRecord& projector = Need(profile, storage::ResultKind::kProjector);
  u.projector_mm = Figure(projector.metrics, "leave_one_out_rms_mm",
                          Where(projector, "metrics", "leave_one_out_rms_mm"));

  // Each eye's own error: the covariance its view result stores (eye_offset_covariance_mm2),
  // else the published standard deviations as a diagonal. Both share the upstream error of the
  // head reading when they were calibrated: the tracker's held-out figure.
  auto eye = [&](const EyeOffsetMsg& e, storage::Eye which, Eigen::Vector3d& p,
                 Eigen::Matrix3d& covariance) {
    Eigen::Vector3d stddev;
    for (int i = 0; i < 3; ++i) {
      p[i] = e.p_receiver_eye_mm()[i];
      stddev[i] = e.stddev_mm()[i];
    }
    covariance = stddev.cwiseAbs2().asDiagonal();
    const storage::ResultRecord* view = nullptr;
    for (const storage::ProfileEntry& entry : profile.entries) {
      if (entry.result.slot.kind == storage::ResultKind::kView && entry.result.slot.eye == which) {
        view = &entry.result;
      }
    }
    if (view != nullptr && view->estimate.is_object() &&
        view->estimate.contains("eye_offset_covariance_mm2")) {
      const std::string where = Where(*view, "estimate", "eye_offset_covariance_mm2");
      const storage::Json& rows = view->estimate.at("eye_offset_covariance_mm2");
      if (!rows.is_array() || rows.size() != 3) throw std::runtime_error(where + " is not 3x3");
      for (int r = 0; r < 3; ++r) {
        covariance.row(r) = Vector(storage::Json{{"row", rows.at(r)}}, "row", where).transpose();
      }
    }
  };
  eye(msg.left_eye(), storage::Eye::kLeft, u.p_receiver_left_eye_mm, u.left_eye_covariance_mm2);
  eye(msg.right_eye(), storage::Eye::kRight, u.p_receiver_right_eye_mm, u.right_eye_covariance_mm2);
  u.eyes_common_mm = u.head_position_mm;
  return u;
}

// The server rebuilds every profile (users x applications) after each change and publishes only
// those that changed; most share their inputs (one device state, a user's eyes for every
// application). The prediction (some 12,000 perceived points) is therefore kept per input:
// exact, since it depends on nothing else. Bounded: the whole cache is dropped past 4096 inputs.
calib::ColocationPrediction CachedPrediction(const calib::ChainUncertainty& u) {
  std::string why;  // checked first: a NaN would break the map's ordering
  if (!u.IsValid(&why)) throw std::invalid_argument(why);
  using Key = std::array<double, 38>;  // every field of ChainUncertainty
  Key key{};
  std::size_t i = 0;
  auto put = [&](const Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) key[i++] = v[k];
  };
  key[i++] = u.phantom_tip_mm;
  put(u.screen_rotation_rad);
  put(u.screen_translation_mm);
  put(u.p_screen_phantom_mm);
  key[i++] = u.head_position_mm;
  key[i++] = u.head_orientation_rad;
  put(u.p_receiver_left_eye_mm);
  put(u.p_receiver_right_eye_mm);
  for (int r = 0; r < 3; ++r) put(u.left_eye_covariance_mm2.row(r).transpose());
  for (int r = 0; r < 3; ++r) put(u.right_eye_covariance_mm2.row(r).transpose());
  key[i++] = u.eyes_common_mm;
  key[i++] = u.projector_mm;
  static std::mutex mutex;
  static std::map<Key, calib::ColocationPrediction> cache;
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto found = cache.find(key);
    if (found != cache.end()) return found->second;
  }
  const calib::ColocationPrediction prediction = calib::PredictColocation(u);
  std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() >= 4096) cache.clear();
  cache.emplace(key, prediction);
  return prediction;
}

}  // namespace

PredictedColocationMsg PredictedColocationFor(const storage::Profile& profile,
                                              const UserProfile& msg) {
  PredictedColocationMsg out;
  try {
    const calib::ColocationPrediction p = CachedPrediction(UncertaintyOf(profile, msg));
    out.present(true);
    out.rms_mm(p.rms_mm);
    out.p95_mm(p.p95_mm);
    out.phantom_mm(p.phantom_mm);
    out.screen_mm(p.screen_mm);
    out.tracker_mm(p.tracker_mm);
    out.eyes_mm(p.eyes_mm);
    out.projector_mm(p.projector_mm);
  } catch (const std::exception& e) {
    out.present(false);
    out.missing(e.what());
  }
  return out;
}

}  // namespace colocate::server
