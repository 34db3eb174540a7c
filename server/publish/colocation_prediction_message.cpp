// The predicted colocation error a profile carries (issue 12), from the stored results the
// profile lists: every stage's declared uncertainty (calib/visual/colocation_prediction.hpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "calib/geometry/rotation.hpp"
#include "calib/visual/colocation_prediction.hpp"
#include "idl/estimates/estimate_json.hpp"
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

// "result 7 (tracker) metrics": the prefix of every message about that part of a result.
std::string Part(const storage::ResultRecord& record, const std::string& part) {
  return "result " + std::to_string(record.id) + " (" + storage::ToString(record.slot.kind) + ") " +
         part;
}

// "result 7 (tracker) metrics.heldout_position_rms_mm": where a figure was looked for.
std::string Where(const storage::ResultRecord& record, const std::string& part,
                  const std::string& key) {
  return Part(record, part) + "." + key;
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

// A stored 3-vector or matrix, read with idl/estimates' checked readers (their messages name
// "<result part>.<key>" and the offending entry).
Eigen::Vector3d Vector(const storage::ResultRecord& record, const storage::Json& part_json,
                       const std::string& part, const std::string& key) {
  return estimates::RequireVector3(estimates::Json(part_json), key, Part(record, part));
}

Eigen::MatrixXd Matrix(const storage::ResultRecord& record, const storage::Json& part_json,
                       const std::string& part, const std::string& key, int size) {
  return estimates::RequireMatrix(estimates::Json(part_json), key, size, size, Part(record, part));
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
  // The full covariance of (dr, dt) where stored, its touch-noise part where stored (chained, the
  // rest is the table's error, counted as the tip's above: it moves the registration and the
  // drawn tip together); an older result's standard deviations as a diagonal (which overstates
  // the error at the tips: rotation and translation correlate).
  if (screen.uncertainty.is_object() && screen.uncertainty.contains("covariance_white")) {
    u.screen_covariance = Matrix(screen, screen.uncertainty, "uncertainty", "covariance_white", 6);
  } else if (screen.uncertainty.is_object() && screen.uncertainty.contains("covariance")) {
    u.screen_covariance = Matrix(screen, screen.uncertainty, "uncertainty", "covariance", 6);
  } else {
    const Eigen::Vector3d rotation_rad =
        Vector(screen, screen.uncertainty, "uncertainty", "rotation_deg") * (calib::kPi / 180.0);
    const Eigen::Vector3d translation_mm =
        Vector(screen, screen.uncertainty, "uncertainty", "translation_mm");
    u.screen_covariance.diagonal() << rotation_rad.cwiseAbs2(), translation_mm.cwiseAbs2();
  }
  u.p_screen_phantom_mm = Vector(screen, screen.estimate, "estimate", "translation_mm");

  // The head's error as a corrected reading shows it held out (never the in-sample fit, which a
  // table can drive to zero); its orientation from the fit (a small term: 0.15 degrees over
  // the eyes' 60 mm lever is 0.16 mm).
  const storage::ResultRecord& tracker = Need(profile, storage::ResultKind::kTracker);
  if (!(tracker.metrics.is_object() && tracker.metrics.value("heldout_count", 0) > 0)) {
    throw std::runtime_error(Where(tracker, "metrics", "heldout_count") +
                             ": no held-out reading was checked");
  }
  u.head_position_mm = Figure(tracker.metrics, "heldout_position_rms_mm",
                              Where(tracker, "metrics", "heldout_position_rms_mm"));
  u.head_orientation_rad = Figure(tracker.metrics, "fit_after_orientation_rms_deg",
                                  Where(tracker, "metrics", "fit_after_orientation_rms_deg")) *
                           (calib::kPi / 180.0) / std::sqrt(3.0);

  const storage::ResultRecord& projector = Need(profile, storage::ResultKind::kProjector);
  // A left-out grid point's residual holds its own reading error (marker_mm per axis) beside
  // the linearisation's error there: only the latter moves an image.
  const double leave_one_out_mm = Figure(projector.metrics, "leave_one_out_rms_mm",
                                         Where(projector, "metrics", "leave_one_out_rms_mm"));
  double marker_mm = 0.0;
  if (projector.solver_options.is_object() && projector.solver_options.contains("noise")) {
    marker_mm = Figure(projector.solver_options.at("noise"), "marker_mm",
                       Where(projector, "solver_options", "noise.marker_mm"));
  }
  u.projector_mm =
      std::sqrt(std::max(0.0, leave_one_out_mm * leave_one_out_mm - 2.0 * marker_mm * marker_mm));

  // How the receiver sits on this user's head (the eye-less view result).
  if (!msg.has_head_frame()) throw std::runtime_error("the user's head frame is not calibrated");
  const PoseMsg& pose = msg.X_receiver_head();
  u.X_receiver_head.linear() =
      calib::QuaternionFromWxyz(pose.q_wxyz()[0], pose.q_wxyz()[1], pose.q_wxyz()[2],
                                pose.q_wxyz()[3], "X_receiver_head")
          .toRotationMatrix();
  u.X_receiver_head.translation() = Eigen::Vector3d(pose.p_mm()[0], pose.p_mm()[1], pose.p_mm()[2]);

  // Each eye's error: the covariance its view result stores (eye_offset_covariance_mm2), else
  // the published standard deviations as a diagonal; the part of it from upstream errors that
  // both eyes share (eye_offset_shared_covariance_mm2, where stored) is drawn once for both.
  auto eye = [&](const EyeOffsetMsg& e, storage::Eye which, Eigen::Vector3d& p,
                 Eigen::Matrix3d& own, Eigen::Matrix3d& shared) {
    Eigen::Vector3d stddev;
    for (int i = 0; i < 3; ++i) {
      p[i] = e.p_receiver_eye_mm()[i];
      stddev[i] = e.stddev_mm()[i];
    }
    own = stddev.cwiseAbs2().asDiagonal();
    shared.setZero();
    const storage::ResultRecord* view = nullptr;
    for (const storage::ProfileEntry& entry : profile.entries) {
      if (entry.result.slot.kind == storage::ResultKind::kView && entry.result.slot.eye == which) {
        view = &entry.result;
      }
    }
    if (view == nullptr || !view->estimate.is_object()) return;
    if (view->estimate.contains("eye_offset_covariance_mm2")) {
      own = Matrix(*view, view->estimate, "estimate", "eye_offset_covariance_mm2", 3);
    }
    if (view->estimate.contains("eye_offset_shared_covariance_mm2")) {
      shared = Matrix(*view, view->estimate, "estimate", "eye_offset_shared_covariance_mm2", 3);
      own -= shared;
    }
  };
  eye(msg.left_eye(), storage::Eye::kLeft, u.p_receiver_left_eye_mm, u.left_eye_covariance_mm2,
      u.left_eye_shared_covariance_mm2);
  eye(msg.right_eye(), storage::Eye::kRight, u.p_receiver_right_eye_mm, u.right_eye_covariance_mm2,
      u.right_eye_shared_covariance_mm2);
  return u;
}

// The server rebuilds every profile key (users + applications + calibrated pairs) after each
// change and publishes only those that changed; most share their inputs (one device state, a
// user's eyes for every application). The prediction (some 12,000 perceived points) is therefore
// kept per input: exact, since it depends on nothing else (the chain's uncertainty and the viewing
// geometry). Bounded: the whole cache is dropped past 4096 inputs.
calib::ColocationPrediction CachedPrediction(const calib::ChainUncertainty& u,
                                             const calib::ColocationGeometry& g) {
  std::string why;  // checked first: a NaN would break the map's ordering
  if (!u.IsValid(&why)) throw std::invalid_argument(why);
  if (!g.IsValid(&why)) throw std::invalid_argument("viewing geometry: " + why);
  using Key = std::array<double, 97 + 15>;  // every field of ChainUncertainty and the geometry
  Key key{};
  std::size_t i = 0;
  auto put = [&](const Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) key[i++] = v[k];
  };
  key[i++] = u.phantom_tip_mm;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) key[i++] = u.screen_covariance(r, c);
  }
  put(u.p_screen_phantom_mm);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) key[i++] = u.X_receiver_head.matrix()(r, c);
  }
  key[i++] = u.head_position_mm;
  key[i++] = u.head_orientation_rad;
  put(u.p_receiver_left_eye_mm);
  put(u.p_receiver_right_eye_mm);
  for (int r = 0; r < 3; ++r) put(u.left_eye_covariance_mm2.row(r).transpose());
  for (int r = 0; r < 3; ++r) put(u.right_eye_covariance_mm2.row(r).transpose());
  for (int r = 0; r < 3; ++r) put(u.left_eye_shared_covariance_mm2.row(r).transpose());
  for (int r = 0; r < 3; ++r) put(u.right_eye_shared_covariance_mm2.row(r).transpose());
  key[i++] = u.projector_mm;
  put(g.p_screen_head_mm);
  put(g.head_half_extent_mm);
  key[i++] = g.head_tilt_rad;
  put(g.p_screen_tip_mm);
  put(g.tip_half_extent_mm);
  key[i++] = static_cast<double>(g.samples);
  key[i++] = static_cast<double>(g.seed);
  static std::mutex mutex;
  static std::map<Key, calib::ColocationPrediction> cache;
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto found = cache.find(key);
    if (found != cache.end()) return found->second;
  }
  const calib::ColocationPrediction prediction = calib::PredictColocation(u, g);
  std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() >= 4096) cache.clear();
  cache.emplace(key, prediction);
  return prediction;
}

}  // namespace

PredictedColocationMsg PredictedColocationFor(const storage::Profile& profile,
                                              const UserProfile& msg,
                                              const calib::ColocationGeometry& geometry) {
  PredictedColocationMsg out;
  try {
    const calib::ColocationPrediction p = CachedPrediction(UncertaintyOf(profile, msg), geometry);
    for (const double figure :
         {p.rms_mm, p.p95_mm, p.phantom_mm, p.screen_mm, p.tracker_mm, p.eyes_mm, p.projector_mm}) {
      // Inputs far beyond any workbench's (a finite but absurd stored figure) can overflow.
      if (!std::isfinite(figure)) throw std::runtime_error("the prediction is not finite");
    }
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
