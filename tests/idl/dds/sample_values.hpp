#pragma once

// Every IDL type filled with distinct, non-default values in every field (nested ones too), for
// the serialization round trips and the two-process exchanges.
#include <string>

#include "idl/colocate.h"

namespace colocate::dds::testing {

// Distinct values: seed + k * 0.5 for the k-th number drawn.
class Values {
 public:
  explicit Values(double seed = 1.0) : next_(seed) {}
  double D() { return next_ += 0.5; }
  long long L() { return static_cast<long long>(D() * 2); }
  std::string S(const std::string& stem) { return stem + "-" + std::to_string(L()); }
  template <std::size_t N>
  void Fill(std::array<double, N>& a) {
    for (auto& x : a) x = D();
  }

 private:
  double next_;
};

inline PoseMsg Pose(Values& v) {
  PoseMsg m;
  v.Fill(m.p_mm());
  m.q_wxyz({0.5, 0.5, 0.5, 0.5});
  return m;
}

inline PhantomGridSample MakePhantomGridSample(Values& v) {
  PhantomGridSample s;
  s.session(v.S("grid-session"));
  s.seq(v.L());
  s.recorded_us(v.L());
  s.record().grid(2);
  v.Fill(s.record().q_mm());
  v.Fill(s.record().psi_rad());
  return s;
}
inline TrackerLinkSample MakeTrackerLinkSample(Values& v) {
  TrackerLinkSample s;
  s.session(v.S("link")), s.seq(v.L()), s.recorded_us(v.L());
  s.record().X_phantom_stylus(Pose(v));
  s.record().X_transmitter_receiver(Pose(v));
  return s;
}
inline PivotPoseSample MakePivotPoseSample(Values& v) {
  PivotPoseSample s;
  s.session(v.S("pivot")), s.seq(v.L()), s.recorded_us(v.L());
  s.record().X_transmitter_receiver(Pose(v));
  return s;
}
inline TouchPointSample MakeTouchPointSample(Values& v) {
  TouchPointSample s;
  s.session(v.S("touch")), s.seq(v.L()), s.recorded_us(v.L());
  s.record().X_transmitter_receiver(Pose(v));
  v.Fill(s.record().p_touched_mm());
  return s;
}
inline EyeAlignmentSample MakeEyeAlignmentSample(Values& v) {
  EyeAlignmentSample s;
  s.session(v.S("eye")), s.seq(v.L()), s.recorded_us(v.L());
  s.record().eye(EYE_RIGHT);
  s.record().X_frame_head(Pose(v));
  v.Fill(s.record().p_marker_mm());
  v.Fill(s.record().p_tip_mm());
  return s;
}
inline WorldPointsSample MakeWorldPointsSample(Values& v) {
  WorldPointsSample s;
  s.session(v.S("world")), s.seq(v.L()), s.recorded_us(v.L());
  v.Fill(s.record().p_origin_mm());
  v.Fill(s.record().x_axis());
  v.Fill(s.record().y_axis());
  s.record().axes_are_points(true);
  s.record().left_handed(true);
  return s;
}
inline ScreenPointSample MakeScreenPointSample(Values& v) {
  ScreenPointSample s;
  s.session(v.S("screen")), s.seq(v.L()), s.recorded_us(v.L());
  s.record().index(3);
  v.Fill(s.record().p_phantom_mm());
  v.Fill(s.record().p_screen_mm());
  return s;
}

inline ProjectorGridSample MakeProjectorGridSample(Values& v) {
  ProjectorGridSample s;
  s.session(v.S("projector")), s.seq(v.L()), s.recorded_us(v.L());
  v.Fill(s.record().p_screen_measured_mm());
  v.Fill(s.record().p_screen_ideal_mm());
  return s;
}

inline MeasurementBatch MakeMeasurementBatch(Values& v) {
  MeasurementBatch b;
  b.request_id(static_cast<unsigned long long>(v.L()));
  b.client_id(v.S("client"));
  b.header().session(v.S("session"));
  b.header().kind(MEASUREMENT_SCREEN);
  b.header().workbench(v.S("bench"));
  b.header().device(v.S("device"));
  b.header().user(v.S("user"));
  b.header().application(v.S("app"));
  b.header().client_id(v.S("client"));
  b.header().started_us(v.L());
  for (int i = 0; i < 2; ++i) {
    b.phantom_grid_samples().push_back(MakePhantomGridSample(v));
    b.tracker_link_samples().push_back(MakeTrackerLinkSample(v));
    b.pivot_pose_samples().push_back(MakePivotPoseSample(v));
    b.touch_point_samples().push_back(MakeTouchPointSample(v));
    b.eye_alignment_samples().push_back(MakeEyeAlignmentSample(v));
    b.world_points_samples().push_back(MakeWorldPointsSample(v));
    b.screen_point_samples().push_back(MakeScreenPointSample(v));
    b.projector_grid_samples().push_back(MakeProjectorGridSample(v));
  }
  return b;
}

inline IngestAck MakeIngestAck(Values& v) {
  IngestAck a;
  a.request_id(static_cast<unsigned long long>(v.L()));
  a.client_id(v.S("client"));
  a.session(v.S("session"));
  a.status(STATUS_CONFLICT);
  a.message(v.S("message"));
  a.durable_seqs({v.L(), v.L(), v.L()});
  SampleRejection r;
  r.seq(v.L()), r.status(STATUS_INVALID_ARGUMENT), r.message(v.S("p_mm[1] is NaN"));
  a.rejections().push_back(r);
  a.stored_count(5), a.duplicate_count(6), a.max_durable_seq(v.L());
  return a;
}

inline SolveRequest MakeSolveRequest(Values& v) {
  SolveRequest r;
  r.request_id(static_cast<unsigned long long>(v.L()));
  r.client_id(v.S("client"));
  r.kind(RESULT_VIEW);
  r.sessions({v.S("s"), v.S("s")});
  r.workbench(v.S("bench")), r.user(v.S("user")), r.application(v.S("app"));
  r.mode(CALIBRATION_MODE_FULL);
  r.model_json("{\"table\": [1, 2]}");
  r.options_json("{\"max_iterations\": 7}");
  r.requested_by(v.S("operator"));
  return r;
}

inline SolveReply MakeSolveReply(Values& v) {
  SolveReply r;
  r.request_id(static_cast<unsigned long long>(v.L()));
  r.client_id(v.S("client"));
  r.status(STATUS_VALIDATION_FAILED);
  r.message(v.S("rms too large"));
  r.result_id(v.L());
  r.lifecycle(LIFECYCLE_CANDIDATE);
  r.lifecycle_reason(v.S("rms_mm 2.5 > 1.0"));
  MetricMsg m;
  m.name("rms_mm"), m.value(v.D());
  r.metrics({m, m});
  r.warnings({v.S("few samples"), v.S("line spread small")});
  r.estimate_json("{\"p_receiver_tip_mm\": [1, 2, 3]}");
  r.solve_duration_us(v.L());
  return r;
}

inline UserProfile MakeUserProfile(Values& v) {
  UserProfile p;
  p.user(v.S("user")), p.application(v.S("app")), p.workbench(v.S("bench"));
  for (EyeOffsetMsg* eye : {&p.left_eye(), &p.right_eye()}) {
    eye->present(true);
    v.Fill(eye->p_receiver_eye_mm());
    v.Fill(eye->stddev_mm());
    eye->result_id(v.L());
  }
  p.has_head_frame(true);
  p.X_receiver_head(Pose(v));
  p.eye_separation_mm(v.D());
  HotspotMsg h;
  h.tool(v.S("stylus")), h.method(RESULT_TOUCH), h.result_id(v.L());
  v.Fill(h.p_receiver_tip_mm());
  v.Fill(h.stddev_mm());
  p.hotspots({h, h});
  p.world_frame().present(true);
  v.Fill(p.world_frame().p_screen_origin_mm());
  v.Fill(p.world_frame().R_screen_local());
  p.world_frame().left_handed(true);
  p.world_frame().result_id(v.L());
  ResultRefMsg ref;
  ref.kind(RESULT_WORLD), ref.has_eye(true), ref.eye(EYE_RIGHT), ref.source(SCOPE_USER_APPLICATION);
  ref.result_id(v.L()), ref.created_us(v.L());
  p.results({ref, ref});
  p.revision(v.L()), p.updated_us(v.L());
  return p;
}

// Profile i (user "user<i>", application "app") at a revision, for the exchange tests.
inline UserProfile ProfileFor(int i, int revision) {
  Values v(100.0 * i + revision);
  UserProfile p = MakeUserProfile(v);
  p.user("user" + std::to_string(i));
  p.application("app");
  p.revision(revision);
  return p;
}

inline DeviceState MakeDeviceState(Values& v) {
  DeviceState d;
  d.workbench(v.S("bench"));
  d.phantom().present(true);
  for (auto& row : d.phantom().rows()) {
    row.d_mm(v.D()), row.a_mm(v.D()), row.alpha_rad(v.D()), row.beta_rad(v.D());
    row.gamma_rad(v.D());
  }
  d.phantom().joint3_absolute(true);
  d.phantom().result_id(v.L());
  auto& reg = d.tracker_registration();
  reg.present(true), reg.X_phantom_transmitter(Pose(v)), reg.X_stylus_receiver(Pose(v));
  v.Fill(reg.std_dev_phantom_transmitter());
  v.Fill(reg.std_dev_stylus_receiver());
  reg.result_id(v.L());
  auto& table = d.tracker_correction();
  table.present(true);
  v.Fill(table.origin_mm());
  table.spacing_mm(v.D());
  table.dims({3, 2, 2});
  BoxMsg box;
  v.Fill(box.min_mm());
  v.Fill(box.max_mm());
  table.regions({box});
  for (int n = 0; n < 12; ++n) {
    CorrectionNodeMsg node;
    v.Fill(node.dp_mm());
    v.Fill(node.rotation_vector_rad());
    node.support(v.D()), node.supported(n % 2 == 0), node.predicted_error_mm(v.D());
    table.nodes().push_back(node);
  }
  table.result_id(v.L());
  table.continuous(true), table.margin_mm(v.D()), table.far_error_mm(v.D());
  table.range_error_at_1m_mm(v.D()), table.range_error_exponent(v.D());
  table.range_error_floor_mm(v.D());
  auto& screen = d.screen_registration();
  screen.present(true), screen.X_screen_phantom(Pose(v)), screen.width_mm(v.D());
  screen.height_mm(v.D()), screen.result_id(v.L());
  d.revision(v.L()), d.updated_us(v.L());
  return d;
}

// A device state whose correction table has `nodes` distinct nodes (a 20x20x20 table is 8000).
inline DeviceState LargeDeviceState(int nodes) {
  Values v(7.0);
  DeviceState d = MakeDeviceState(v);
  d.tracker_correction().nodes().resize(static_cast<std::size_t>(nodes));
  for (auto& node : d.tracker_correction().nodes()) {
    v.Fill(node.dp_mm());
    v.Fill(node.rotation_vector_rad());
  }
  return d;
}

inline HistoryRequest MakeHistoryRequest(Values& v) {
  HistoryRequest r;
  r.request_id(static_cast<unsigned long long>(v.L())), r.client_id(v.S("client"));
  r.user(v.S("user")), r.application(v.S("app")), r.device(v.S("phantom"));
  r.has_kind(true), r.kind(RESULT_TRACKER), r.has_lifecycle(true), r.lifecycle(LIFECYCLE_RETIRED);
  r.from_us(v.L()), r.to_us(v.L()), r.before_id(v.L()), r.limit(17);
  return r;
}

inline HistoryReply MakeHistoryReply(Values& v) {
  HistoryReply r;
  r.request_id(static_cast<unsigned long long>(v.L())), r.client_id(v.S("client"));
  r.status(STATUS_NOT_FOUND), r.message(v.S("no user"));
  ResultSummaryMsg s;
  s.result_id(v.L()), s.kind(RESULT_SCREEN), s.scope(SCOPE_APPLICATION);
  s.workbench(v.S("bench")), s.device(v.S("dev")), s.user(v.S("u")), s.application(v.S("a"));
  s.has_eye(true), s.eye(EYE_RIGHT), s.lifecycle(LIFECYCLE_ACTIVE);
  s.lifecycle_reason(v.S("activated")), s.has_rms(true), s.rms_mm(v.D());
  s.sample_count(v.L()), s.source_sessions({v.S("s1"), v.S("s2")});
  s.requested_by(v.S("who")), s.created_us(v.L()), s.replaced_id(v.L());
  s.metrics_json("{\"rms_mm\": 0.4}");
  r.results({s, s});
  r.next_before_id(v.L());
  return r;
}

inline ActivateRequest MakeActivateRequest(Values& v) {
  ActivateRequest r;
  r.request_id(static_cast<unsigned long long>(v.L())), r.client_id(v.S("client"));
  r.result_id(v.L()), r.actor(v.S("admin")), r.reason(v.S("better"));
  return r;
}

inline RollbackRequest MakeRollbackRequest(Values& v) {
  RollbackRequest r;
  r.request_id(static_cast<unsigned long long>(v.L())), r.client_id(v.S("client"));
  r.kind(RESULT_VIEW), r.scope(SCOPE_USER), r.workbench(v.S("b")), r.device(v.S("d"));
  r.user(v.S("u")), r.application(v.S("a")), r.has_eye(true), r.eye(EYE_RIGHT);
  r.actor(v.S("admin")), r.reason(v.S("regression"));
  return r;
}

inline AdminReply MakeAdminReply(Values& v) {
  AdminReply r;
  r.request_id(static_cast<unsigned long long>(v.L())), r.client_id(v.S("client"));
  r.status(STATUS_BUSY), r.message(v.S("later"));
  r.active_result_id(v.L()), r.previous_result_id(v.L());
  return r;
}

inline ServerStatus MakeServerStatus(Values& v) {
  ServerStatus s;
  s.server_id(v.S("server")), s.workbench(v.S("bench")), s.state(SERVER_STOPPING);
  s.version("0.1.0"), s.database_path("/var/lib/colocate/db.sqlite");
  s.started_us(v.L()), s.updated_us(v.L());
  s.samples_stored(7), s.solves_completed(8), s.solves_pending(9), s.clients_seen(10);
  return s;
}

}  // namespace colocate::dds::testing
