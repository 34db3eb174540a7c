#include "server/publish/estimate_parsing.hpp"

#include "calib/geometry/rotation.hpp"
#include "idl/estimates/registration_estimates.hpp"
#include "storage/names.hpp"

namespace colocate::server::internal {

std::string EstimateWhere(const storage::ResultRecord& record) {
  std::string slot = storage::ToString(record.slot.kind);
  if (record.slot.eye) slot += std::string("/") + storage::ToString(*record.slot.eye);
  return "result " + std::to_string(record.id) + " (" + slot + ") estimate";
}

PoseMsg ToPoseMsg(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q = Eigen::Quaterniond(X.linear()).normalized();
  PoseMsg msg;
  msg.p_mm(ToArray(X.translation()));
  msg.q_wxyz({q.w(), q.x(), q.y(), q.z()});
  return msg;
}

std::array<double, 3> ToArray(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace colocate::server::internal
