#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>

#include "idl/colocate.h"

// Receiver-side checks shared by the client library's decoders: every failure is a
// wire::WireError naming the field.
namespace colocate::client::detail {

// Throws WireError(field, "is not finite") for NaN or infinity.
double Finite(double value, const std::string& field);
Eigen::Vector3d FiniteVector3(const std::array<double, 3>& v, const std::string& field);
// A PoseMsg as a rigid transform; the quaternion must be unit within 1e-3.
Eigen::Isometry3d DecodePose(const PoseMsg& pose, const std::string& field);
PoseMsg EncodePose(const Eigen::Isometry3d& X);

}  // namespace colocate::client::detail
