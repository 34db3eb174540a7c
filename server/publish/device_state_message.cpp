// ToWireDeviceState: a workbench's PHANToM table, tracker registration and correction table,
// screen registration and projector linearisation, from its active device-scope results.
#include <map>

#include "calib/geometry/rotation.hpp"
#include "idl/estimates/phantom_estimates.hpp"
#include "idl/estimates/registration_estimates.hpp"
#include "idl/estimates/tracker_estimates.hpp"
#include "server/publish/estimate_parsing.hpp"
#include "server/publish/state_messages.hpp"
#include "storage/names.hpp"

namespace colocate::server {
namespace {

using internal::ParseEstimate;
using internal::ToArray;
using internal::ToPoseMsg;

// The PHANToM result (PhantomResultToJson(...).at("model"): the MODEL.json form).
PhantomTableMsg PhantomTableFrom(const storage::ResultRecord& record) {
  const calib::PhantomModel model =
      ParseEstimate(record, [](const estimates::Json& j, const std::string& where) {
        return estimates::ParsePhantomModel(j, where);
      });
  PhantomTableMsg msg;
  msg.present(true);
  for (int row = 0; row < calib::kDhhRowCount; ++row) {
    const calib::DhhRow values = calib::RowOf(model.table, row);
    DhhRowMsg& out = msg.rows()[static_cast<std::size_t>(row)];
    out.d_mm(values.d_mm);
    out.a_mm(values.a_mm);
    out.alpha_rad(values.alpha_rad);
    out.beta_rad(values.beta_rad);
    out.gamma_rad(values.gamma_rad);
  }
  msg.joint3_absolute(model.joint3 == calib::Joint3Convention::kAbsolute);
  msg.result_id(record.id);
  return msg;
}

// A registration pose's standard deviations as TrackerCalibrationToJson stores them
// (std_dev: rotation_deg, translation_mm), as the message's (rx, ry, rz) rad then (tx, ty, tz)
// mm. Zero when the file has none.
std::array<double, 6> PoseStdDev(const estimates::Json& pose, const std::string& where) {
  std::array<double, 6> out{};
  if (!pose.is_object() || !pose.contains("std_dev")) return out;
  const estimates::Json& sd = pose.at("std_dev");
  const Eigen::Vector3d rotation_rad =
      estimates::RequireVector3(sd, "rotation_deg", where + ".std_dev") * calib::DegToRad(1.0);
  const Eigen::Vector3d translation_mm =
      estimates::RequireVector3(sd, "translation_mm", where + ".std_dev");
  for (int i = 0; i < 3; ++i) {
    out[static_cast<std::size_t>(i)] = rotation_rad[i];
    out[static_cast<std::size_t>(i) + 3] = translation_mm[i];
  }
  return out;
}

// The tracker result (TrackerCalibrationToJson), read by estimates::TrackerCalibrationFromJson,
// which checks the table (node count, finite values, region boxes) as calib::CorrectionTable does.
void SetTracker(const storage::ResultRecord& record, DeviceState& state) {
  ParseEstimate(record, [&](const estimates::Json& j, const std::string& where) {
    const estimates::LoadedTrackerCalibration loaded =
        estimates::TrackerCalibrationFromJson(j, where);
    const estimates::Json& registration = j.at("registration");
    const std::string reg_where = where + ".registration";

    TrackerRegistrationMsg reg;
    reg.present(true);
    reg.X_phantom_transmitter(ToPoseMsg(loaded.X_phantom_transmitter));
    reg.X_stylus_receiver(ToPoseMsg(loaded.X_stylus_receiver));
    reg.std_dev_phantom_transmitter(
        PoseStdDev(registration.at("X_phantom_transmitter"), reg_where + ".X_phantom_transmitter"));
    reg.std_dev_stylus_receiver(
        PoseStdDev(registration.at("X_stylus_receiver"), reg_where + ".X_stylus_receiver"));
    reg.result_id(record.id);

    const calib::CorrectionTable& table = loaded.table;
    const calib::GridGeometry& grid = table.grid();
    CorrectionTableMsg msg;
    msg.present(true);
    msg.origin_mm(ToArray(grid.origin_mm));
    msg.spacing_mm(grid.spacing_mm);
    msg.dims({grid.dims[0], grid.dims[1], grid.dims[2]});
    constexpr std::size_t kMaxRegions = 64;  // the IDL's bound
    if (table.regions().size() > kMaxRegions) {
      throw std::runtime_error(where + ".table.regions: " + std::to_string(table.regions().size()) +
                               " region boxes, the message carries at most " +
                               std::to_string(kMaxRegions));
    }
    for (const calib::Box3& box : table.regions()) {
      BoxMsg b;
      b.min_mm(ToArray(box.min_mm));
      b.max_mm(ToArray(box.max_mm));
      msg.regions().push_back(b);
    }
    // What a client's reader takes (dds::kMaxDeviceStateBytes): a larger table would be dropped.
    if (table.nodes().size() > storage::kMaxCorrectionNodes) {
      throw std::runtime_error(where + ".table.nodes: " + std::to_string(table.nodes().size()) +
                               " nodes, the message carries at most " +
                               std::to_string(storage::kMaxCorrectionNodes));
    }
    msg.nodes().reserve(table.nodes().size());
    for (const calib::NodeCorrection& node : table.nodes()) {
      CorrectionNodeMsg n;
      n.dp_mm(ToArray(node.dp_mm));
      n.rotation_vector_rad(ToArray(node.rotation_vector_rad));
      n.support(node.support);
      n.supported(node.supported);
      n.predicted_error_mm(node.predicted_error_mm);
      msg.nodes().push_back(n);
    }
    msg.result_id(record.id);
    msg.continuous(table.trust().continuous);
    msg.margin_mm(table.trust().margin_mm);
    msg.far_error_mm(table.trust().far_error_mm);
    msg.range_error_at_1m_mm(table.trust().range_error.at_1m_mm);
    msg.range_error_exponent(table.trust().range_error.exponent);
    msg.range_error_floor_mm(table.trust().range_floor_mm);

    state.tracker_registration(std::move(reg));
    state.tracker_correction(std::move(msg));
    return 0;
  });
}

// The screen result (ScreenRegistrationToJson): X_screen_phantom (4x4), width_mm, height_mm.
ScreenRegistrationMsg ScreenFrom(const storage::ResultRecord& record) {
  return ParseEstimate(record, [&](const estimates::Json& j, const std::string& where) {
    ScreenRegistrationMsg msg;
    msg.present(true);
    msg.X_screen_phantom(ToPoseMsg(estimates::RequireRigidMatrix(j, "X_screen_phantom", where)));
    const double width_mm = estimates::RequireNumber(j, "width_mm", where);
    const double height_mm = estimates::RequireNumber(j, "height_mm", where);
    if (!(width_mm > 0.0)) throw std::runtime_error(where + ".width_mm: must be positive");
    if (!(height_mm > 0.0)) throw std::runtime_error(where + ".height_mm: must be positive");
    msg.width_mm(width_mm);
    msg.height_mm(height_mm);
    msg.result_id(record.id);
    return msg;
  });
}

// The projector result (ProjectorLinearizationToJson), read by
// estimates::ProjectorCorrectionFromJson (degree at most 5: the message's 42 coefficients).
ProjectorCorrectionMsg ProjectorFrom(const storage::ResultRecord& record) {
  return ParseEstimate(record, [&](const estimates::Json& j, const std::string& where) {
    const calib::ProjectorCorrection c = estimates::ProjectorCorrectionFromJson(j, where);
    ProjectorCorrectionMsg msg;
    msg.present(true);
    std::array<double, 9> h{};
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) h[static_cast<std::size_t>(3 * r + k)] = c.homography(r, k);
    }
    msg.homography(h);
    msg.polynomial_degree(c.polynomial_degree);
    msg.centre_mm({c.centre_mm.x(), c.centre_mm.y()});
    msg.scale_mm(c.scale_mm);
    for (Eigen::Index r = 0; r < c.coefficients.rows(); ++r) {
      for (Eigen::Index k = 0; k < c.coefficients.cols(); ++k) {
        msg.coefficients().push_back(c.coefficients(r, k));
      }
    }
    msg.rms_mm(j.contains("leave_one_out_rms_mm") && j.at("leave_one_out_rms_mm").is_number()
                   ? j.at("leave_one_out_rms_mm").get<double>()
                   : 0.0);
    msg.result_id(record.id);
    return msg;
  });
}

}  // namespace

DeviceState ToWireDeviceState(const std::string& workbench,
                              const std::vector<storage::ResultRecord>& active_results,
                              std::int64_t revision, std::int64_t updated_us) {
  // One result per kind: the newest (highest id) active device result of the workbench, should
  // the workbench have two devices of a kind with a result each.
  std::map<storage::ResultKind, const storage::ResultRecord*> chosen;
  for (const storage::ResultRecord& r : active_results) {
    if (r.status != storage::ResultStatus::kActive || r.slot.scope != storage::Scope::kDevice ||
        r.slot.workbench != workbench) {
      continue;
    }
    const storage::ResultRecord*& slot = chosen[r.slot.kind];
    if (slot == nullptr || r.id > slot->id) slot = &r;
  }
  DeviceState state;
  state.workbench(workbench);
  for (const auto& [kind, record] : chosen) {
    switch (kind) {
      case storage::ResultKind::kPhantom:
        state.phantom(PhantomTableFrom(*record));
        break;
      case storage::ResultKind::kTracker:
        SetTracker(*record, state);
        break;
      case storage::ResultKind::kScreen:
        state.screen_registration(ScreenFrom(*record));
        break;
      case storage::ResultKind::kProjector:
        state.projector(ProjectorFrom(*record));
        break;
      default:
        break;  // hotspots, views and world frames belong to profiles
    }
  }
  state.revision(revision);
  state.updated_us(updated_us);
  return state;
}

bool SameContent(const DeviceState& a, const DeviceState& b) {
  DeviceState a_content = a;
  a_content.revision(b.revision());
  a_content.updated_us(b.updated_us());
  return a_content == b;
}

}  // namespace colocate::server
