// Poses and measurement records between storage and the IDL, and filling a batch.
#include <limits>

#include "calib/geometry/rotation.hpp"
#include "idl/wire/records.hpp"
#include "storage/names.hpp"

// One rotation tolerance across the project: storage refuses exactly the quaternions calib does.
static_assert(colocate::storage::kQuaternionNormTolerance == colocate::calib::kRotationTolerance);

namespace colocate::wire {
namespace internal {
namespace {

std::int32_t ToLong(std::int64_t value, const char* field) {
  if (value < std::numeric_limits<std::int32_t>::min() ||
      value > std::numeric_limits<std::int32_t>::max()) {
    throw std::invalid_argument(std::string(field) + ": " + std::to_string(value) +
                                " does not fit the message's 32-bit integer");
  }
  return static_cast<std::int32_t>(value);
}

// Appends one sample of wire type `WireSampleT` with the record of `m`.
template <typename WireSampleT, typename StorageT>
void Append(std::vector<WireSampleT>& samples, const std::string& session, const WireSample& s,
            const StorageT& m) {
  WireSampleT out;
  out.session(session);
  out.seq(s.seq);
  out.recorded_us(s.recorded_us);
  out.record(ToRecord(m));
  samples.push_back(std::move(out));
}

}  // namespace

std::array<std::size_t, storage::kMeasurementKindCount> SequenceSizes(const MeasurementBatch& b) {
  return {b.phantom_grid_samples().size(),  b.tracker_link_samples().size(),
          b.pivot_pose_samples().size(),    b.touch_point_samples().size(),
          b.eye_alignment_samples().size(), b.world_points_samples().size(),
          b.screen_point_samples().size(),  b.projector_grid_samples().size()};
}

PhantomGridRecord ToRecord(const storage::PhantomGridSample& m) {
  PhantomGridRecord r;
  r.grid(ToLong(m.grid, "grid"));
  r.q_mm(m.q_mm);
  r.psi_rad(m.psi_rad);
  return r;
}
TrackerLinkRecord ToRecord(const storage::TrackerLinkSample& m) {
  TrackerLinkRecord r;
  r.X_phantom_stylus(ToWire(m.X_phantom_stylus));
  r.X_transmitter_receiver(ToWire(m.X_transmitter_receiver));
  r.has_joints(m.has_joints);
  r.psi_rad(m.psi_rad);
  return r;
}
PivotPoseRecord ToRecord(const storage::PivotPose& m) {
  PivotPoseRecord r;
  r.X_transmitter_receiver(ToWire(m.X_transmitter_receiver));
  r.raw(m.raw);
  return r;
}
TouchPointRecord ToRecord(const storage::TouchPoint& m) {
  TouchPointRecord r;
  r.X_transmitter_receiver(ToWire(m.X_transmitter_receiver));
  r.p_touched_mm(m.p_touched_mm);
  r.raw(m.raw);
  r.has_joints(m.has_joints);
  r.psi_rad(m.psi_rad);
  return r;
}
EyeAlignmentRecord ToRecord(const storage::EyeAlignment& m) {
  EyeAlignmentRecord r;
  r.eye(ToWire(m.eye));
  r.X_frame_head(ToWire(m.X_frame_head));
  r.p_marker_mm(m.p_marker_mm);
  r.p_tip_mm(m.p_tip_mm);
  r.raw(m.raw);
  r.psi_rad(m.psi_rad);
  return r;
}
WorldPointsRecord ToRecord(const storage::WorldPoints& m) {
  WorldPointsRecord r;
  r.p_origin_mm(m.p_origin_mm);
  r.x_axis(m.x_axis);
  r.y_axis(m.y_axis);
  r.axes_are_points(m.axes_are_points);
  r.left_handed(m.left_handed);
  r.has_joints(m.has_joints);
  r.psi_origin_rad(m.psi_origin_rad);
  r.psi_x_rad(m.psi_x_rad);
  r.psi_y_rad(m.psi_y_rad);
  return r;
}
ScreenPointRecord ToRecord(const storage::ScreenPoint& m) {
  ScreenPointRecord r;
  r.index(ToLong(m.index, "index"));
  r.p_phantom_mm(m.p_phantom_mm);
  r.p_screen_mm(m.p_screen_mm);
  r.has_joints(m.has_joints);
  r.psi_rad(m.psi_rad);
  r.screen_size_mm(m.screen_size_mm);
  return r;
}
ProjectorGridRecord ToRecord(const storage::ProjectorGridPoint& m) {
  ProjectorGridRecord r;
  r.p_screen_measured_mm(m.p_measured_mm);
  r.p_screen_ideal_mm(m.p_ideal_mm);
  return r;
}

storage::PhantomGridSample FromRecord(const PhantomGridRecord& r) {
  storage::PhantomGridSample m;
  m.grid = r.grid();
  m.q_mm = r.q_mm();
  m.psi_rad = r.psi_rad();
  return m;
}
storage::TrackerLinkSample FromRecord(const TrackerLinkRecord& r) {
  // In raw form the stylus pose is the server's to compute: whatever the sender left in
  // X_phantom_stylus (often the IDL's all-zero default) is replaced by the identity.
  return {r.has_joints() ? storage::PoseRecord{} : FromWire(r.X_phantom_stylus()),
          FromWire(r.X_transmitter_receiver()), r.has_joints(), r.psi_rad()};
}
storage::PivotPose FromRecord(const PivotPoseRecord& r) {
  return {FromWire(r.X_transmitter_receiver()), r.raw()};
}
storage::TouchPoint FromRecord(const TouchPointRecord& r) {
  // With joint readings the point is the server's to compute: what the sender left in
  // p_touched_mm is replaced by zeros (as a raw link's stylus pose is by the identity).
  return {FromWire(r.X_transmitter_receiver()),
          r.has_joints() ? std::array<double, 3>{} : r.p_touched_mm(), r.raw(), r.has_joints(),
          r.psi_rad()};
}
storage::EyeAlignment FromRecord(const EyeAlignmentRecord& r) {
  storage::EyeAlignment m;
  m.eye = FromWire(r.eye(), "eye");
  m.X_frame_head = FromWire(r.X_frame_head());
  m.p_marker_mm = r.p_marker_mm();
  // In raw form the tip is the server's to compute from the joint readings.
  m.p_tip_mm = r.raw() ? std::array<double, 3>{} : r.p_tip_mm();
  m.raw = r.raw();
  m.psi_rad = r.psi_rad();
  return m;
}
storage::WorldPoints FromRecord(const WorldPointsRecord& r) {
  storage::WorldPoints m;
  m.p_origin_mm = r.p_origin_mm();
  m.x_axis = r.x_axis();
  m.y_axis = r.y_axis();
  m.axes_are_points = r.axes_are_points();
  m.left_handed = r.left_handed();
  m.has_joints = r.has_joints();
  m.psi_origin_rad = r.psi_origin_rad();
  m.psi_x_rad = r.psi_x_rad();
  m.psi_y_rad = r.psi_y_rad();
  if (m.has_joints) {  // the points are the server's to compute
    m.p_origin_mm = {};
    m.x_axis = {};
    m.y_axis = {};
  }
  return m;
}
storage::ScreenPoint FromRecord(const ScreenPointRecord& r) {
  storage::ScreenPoint m;
  m.index = r.index();
  // In raw form the touched point is the server's to compute from the joint readings.
  m.p_phantom_mm = r.has_joints() ? std::array<double, 3>{} : r.p_phantom_mm();
  m.p_screen_mm = r.p_screen_mm();
  m.has_joints = r.has_joints();
  m.psi_rad = r.psi_rad();
  m.screen_size_mm = r.screen_size_mm();
  return m;
}
storage::ProjectorGridPoint FromRecord(const ProjectorGridRecord& r) {
  return {r.p_screen_measured_mm(), r.p_screen_ideal_mm()};
}

}  // namespace internal

PoseMsg ToWire(const storage::PoseRecord& pose) {
  PoseMsg msg;
  msg.p_mm(pose.p_mm);
  msg.q_wxyz(pose.q_wxyz);
  return msg;
}

storage::PoseRecord FromWire(const PoseMsg& pose) { return {pose.p_mm(), pose.q_wxyz()}; }

SessionHeader ToWireHeader(const storage::SessionSpec& spec) {
  SessionHeader header;
  header.session(spec.name);
  header.kind(ToWire(spec.kind));
  header.workbench(spec.workbench);
  header.device(spec.device);
  header.user(spec.user.value_or(""));
  header.application(spec.application.value_or(""));
  header.client_id(spec.client);
  header.started_us(spec.started_us);
  return header;
}

void AppendSample(MeasurementBatch& batch, const WireSample& sample) {
  const auto batch_kind = static_cast<std::uint32_t>(batch.header().kind());
  const auto sample_kind = static_cast<std::uint32_t>(sample.data.index());
  if (batch_kind != sample_kind) {
    const std::string batch_name = batch_kind < storage::kMeasurementKindCount
                                       ? storage::ToString(storage::MeasurementKind(batch_kind))
                                       : "unknown kind " + std::to_string(batch_kind);
    throw std::invalid_argument("AppendSample: a " +
                                std::string(storage::ToString(storage::KindOf(sample.data))) +
                                " sample does not belong in a batch of " + batch_name);
  }
  const std::string& session = batch.header().session();
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, storage::PhantomGridSample>) {
          internal::Append(batch.phantom_grid_samples(), session, sample, m);
        } else if constexpr (std::is_same_v<T, storage::TrackerLinkSample>) {
          internal::Append(batch.tracker_link_samples(), session, sample, m);
        } else if constexpr (std::is_same_v<T, storage::PivotPose>) {
          internal::Append(batch.pivot_pose_samples(), session, sample, m);
        } else if constexpr (std::is_same_v<T, storage::TouchPoint>) {
          internal::Append(batch.touch_point_samples(), session, sample, m);
        } else if constexpr (std::is_same_v<T, storage::EyeAlignment>) {
          internal::Append(batch.eye_alignment_samples(), session, sample, m);
        } else if constexpr (std::is_same_v<T, storage::WorldPoints>) {
          internal::Append(batch.world_points_samples(), session, sample, m);
        } else if constexpr (std::is_same_v<T, storage::ScreenPoint>) {
          internal::Append(batch.screen_point_samples(), session, sample, m);
        } else {
          static_assert(std::is_same_v<T, storage::ProjectorGridPoint>);
          internal::Append(batch.projector_grid_samples(), session, sample, m);
        }
      },
      sample.data);
}

std::size_t SampleCount(const MeasurementBatch& batch) {
  std::size_t count = 0;
  for (const std::size_t n : internal::SequenceSizes(batch)) count += n;
  return count;
}

}  // namespace colocate::wire
