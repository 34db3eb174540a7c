#pragma once

// Builds published state messages (UserProfile, DeviceState) from calib/ values, field by field
// as the IDL documents them, so the client library's decoders can be checked against the
// values they came from.
#include <Eigen/Geometry>

#include <string>

#include "calib/phantom/phantom_model.hpp"
#include "calib/registration/projector_correction.hpp"
#include "calib/tracker/correction_table.hpp"
#include "idl/colocate.h"
#include "idl/wire/wire.hpp"

namespace colocate::client::testing {

// The field a WireError names, or "" when `f` does not throw one.
template <class F>
std::string FieldOfError(F&& f) {
  try {
    f();
  } catch (const wire::WireError& e) {
    return e.field();
  }
  return "";
}

// The message the server publishes for `c` (server/publish builds it the same way from the
// stored estimate; tests/server/solve checks that side).
inline ProjectorCorrectionMsg ProjectorCorrection(const calib::ProjectorCorrection& c,
                                                  std::int64_t result_id) {
  ProjectorCorrectionMsg msg;
  msg.present(true);
  std::array<double, 9> h{};
  for (int i = 0; i < 9; ++i) h[static_cast<std::size_t>(i)] = c.homography(i / 3, i % 3);
  msg.homography(h);
  msg.polynomial_degree(c.polynomial_degree);
  msg.centre_mm({c.centre_mm.x(), c.centre_mm.y()});
  msg.scale_mm(c.scale_mm);
  for (Eigen::Index r = 0; r < c.coefficients.rows(); ++r) {
    for (Eigen::Index k = 0; k < c.coefficients.cols(); ++k) {
      msg.coefficients().push_back(c.coefficients(r, k));
    }
  }
  msg.rms_mm(0.12);
  msg.result_id(result_id);
  return msg;
}

inline std::array<double, 3> A3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

inline PoseMsg Pose(const Eigen::Isometry3d& X) {
  PoseMsg pose;
  const Eigen::Quaterniond q(X.linear());
  pose.p_mm(A3(X.translation()));
  pose.q_wxyz({q.w(), q.x(), q.y(), q.z()});
  return pose;
}

inline EyeOffsetMsg Eye(const Eigen::Vector3d& p_receiver_eye, std::int64_t result_id) {
  EyeOffsetMsg eye;
  eye.present(true);
  eye.p_receiver_eye_mm(A3(p_receiver_eye));
  eye.stddev_mm({0.4, 0.5, 0.6});
  eye.result_id(result_id);
  return eye;
}

inline UserProfile ProfileMessage(const std::string& user, const std::string& application,
                                  std::int64_t revision) {
  UserProfile p;
  p.user(user);
  p.application(application);
  p.workbench("bench-1");
  p.revision(revision);
  p.updated_us(1'700'000'000'000'000 + revision);
  p.X_receiver_head(Pose(Eigen::Isometry3d::Identity()));
  return p;
}

inline PhantomTableMsg PhantomTable(const calib::PhantomModel& model, std::int64_t result_id) {
  PhantomTableMsg msg;
  msg.present(true);
  for (int j = 0; j < calib::kDhhRowCount; ++j) {
    const calib::DhhRow row = calib::RowOf(model.table, j);
    DhhRowMsg r;
    r.d_mm(row.d_mm);
    r.a_mm(row.a_mm);
    r.alpha_rad(row.alpha_rad);
    r.beta_rad(row.beta_rad);
    r.gamma_rad(row.gamma_rad);
    msg.rows()[static_cast<std::size_t>(j)] = r;
  }
  msg.joint3_absolute(model.joint3 == calib::Joint3Convention::kAbsolute);
  msg.result_id(result_id);
  return msg;
}

inline CorrectionTableMsg CorrectionTable(const calib::CorrectionTable& table,
                                          std::int64_t result_id) {
  CorrectionTableMsg msg;
  msg.present(true);
  msg.origin_mm(A3(table.grid().origin_mm));
  msg.spacing_mm(table.grid().spacing_mm);
  msg.dims({table.grid().dims[0], table.grid().dims[1], table.grid().dims[2]});
  for (const auto& box : table.regions()) {
    BoxMsg b;
    b.min_mm(A3(box.min_mm));
    b.max_mm(A3(box.max_mm));
    msg.regions().push_back(b);
  }
  for (const auto& n : table.nodes()) {
    CorrectionNodeMsg node;
    node.dp_mm(A3(n.dp_mm));
    node.rotation_vector_rad(A3(n.rotation_vector_rad));
    node.support(n.support);
    node.supported(n.supported);
    node.predicted_error_mm(n.predicted_error_mm);
    msg.nodes().push_back(node);
  }
  msg.result_id(result_id);
  msg.continuous(table.trust().continuous);
  msg.margin_mm(table.trust().margin_mm);
  msg.far_error_mm(table.trust().far_error_mm);
  msg.range_error_at_1m_mm(table.trust().range_error.at_1m_mm);
  msg.range_error_exponent(table.trust().range_error.exponent);
  msg.range_error_floor_mm(table.trust().range_floor_mm);
  return msg;
}

}  // namespace colocate::client::testing
