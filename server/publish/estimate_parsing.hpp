#pragma once

#include <Eigen/Geometry>
#include <string>

#include "idl/colocate.h"
#include "idl/estimates/estimate_json.hpp"
#include "storage/results.hpp"

// Internal to colocate_server_publish: reading one stored estimate back with idl/estimates'
// parsers, with every error naming the result and the key.
namespace colocate::server::internal {

// "result 12 (view/left) estimate": the prefix of every message about that estimate.
std::string EstimateWhere(const storage::ResultRecord& record);

// Checks the form's "version", then runs `parse(json, where)` on the record's estimate (as
// idl/estimates' ordered JSON). Any failure becomes std::runtime_error "<where>[.key]: <reason>",
// so the message names the result id and the key whatever threw (idl/estimates, calib's rotation
// checks, nlohmann).
template <typename Parse>
auto ParseEstimate(const storage::ResultRecord& record, Parse parse) {
  const std::string where = EstimateWhere(record);
  try {
    const estimates::Json json(record.estimate);
    estimates::RequireFormVersion(json, where);
    return parse(json, where);
  } catch (const std::exception& e) {
    const std::string message = e.what();
    if (message.compare(0, where.size(), where) == 0) throw std::runtime_error(message);
    throw std::runtime_error(where + ": " + message);
  }
}

// A pose message from a rigid transform (w-first unit quaternion).
PoseMsg ToPoseMsg(const Eigen::Isometry3d& X);
std::array<double, 3> ToArray(const Eigen::Vector3d& v);

}  // namespace colocate::server::internal
