#include "idl/estimates/estimate_json.hpp"

#include <cmath>
#include <stdexcept>

#include "calib/geometry/rotation.hpp"

namespace colocate::estimates {

int RequireFormVersion(const Json& form, const std::string& where) {
  if (!form.is_object() || !form.contains("version")) return 1;
  const Json& v = form.at("version");
  if (!v.is_number_integer()) throw std::runtime_error(where + ".version: expected an integer");
  const long version = v.get<long>();
  if (version < 1 || version > kFormVersion) {
    throw std::runtime_error(where + ".version: " + std::to_string(version) +
                             " is not a version this build reads (1.." +
                             std::to_string(kFormVersion) + ")");
  }
  return static_cast<int>(version);
}

void RejectUnknownKeys(const Json& value, std::initializer_list<std::string_view> known,
                       const std::string& where) {
  if (!value.is_object()) throw std::runtime_error(where + ": expected an object");
  for (const auto& item : value.items()) {
    bool found = false;
    for (const auto k : known) found = found || item.key() == k;
    if (!found) {
      std::string list;
      for (const auto k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      throw std::runtime_error(where + ": unknown key '" + item.key() + "' (known: " + list + ")");
    }
  }
}

double RequireNumber(const Json& object, const std::string& key, const std::string& where) {
  if (!object.contains(key)) throw std::runtime_error(where + ": missing key '" + key + "'");
  const Json& v = object.at(key);
  if (!v.is_number()) throw std::runtime_error(where + "." + key + ": expected a number");
  const double value = v.get<double>();
  if (!std::isfinite(value)) throw std::runtime_error(where + "." + key + ": not finite");
  return value;
}

std::string RequireString(const Json& object, const std::string& key, const std::string& where) {
  if (!object.contains(key)) throw std::runtime_error(where + ": missing key '" + key + "'");
  const Json& v = object.at(key);
  if (!v.is_string()) throw std::runtime_error(where + "." + key + ": expected a string");
  return v.get<std::string>();
}

Eigen::Vector3d RequireVector3(const Json& object, const std::string& key,
                               const std::string& where) {
  if (!object.contains(key)) throw std::runtime_error(where + ": missing key '" + key + "'");
  const Json& v = object.at(key);
  if (!v.is_array() || v.size() != 3) {
    throw std::runtime_error(where + "." + key + ": expected an array of three numbers");
  }
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) {
      throw std::runtime_error(where + "." + key + "[" + std::to_string(i) +
                               "]: expected a finite number");
    }
    out(i) = v[i].get<double>();
  }
  return out;
}

Json Vector3ToJson(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json PoseToJson(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return {{"translation_mm", Vector3ToJson(X.translation())},
          {"quaternion_wxyz", Json::array({q.w(), q.x(), q.y(), q.z()})}};
}

Eigen::Isometry3d PoseFromJson(const Json& object, const std::string& where) {
  RejectUnknownKeys(object, {"translation_mm", "quaternion_wxyz", "std_dev"}, where);
  const Eigen::Vector3d t = RequireVector3(object, "translation_mm", where);
  if (!object.contains("quaternion_wxyz")) {
    throw std::runtime_error(where + ": missing key 'quaternion_wxyz'");
  }
  const Json& q = object.at("quaternion_wxyz");
  if (!q.is_array() || q.size() != 4) {
    throw std::runtime_error(where + ".quaternion_wxyz: expected an array of four numbers");
  }
  double c[4];
  for (int i = 0; i < 4; ++i) {
    if (!q[i].is_number()) {
      throw std::runtime_error(where + ".quaternion_wxyz[" + std::to_string(i) +
                               "]: expected a number");
    }
    c[i] = q[i].get<double>();
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  try {
    X.linear() =
        calib::QuaternionFromWxyz(c[0], c[1], c[2], c[3], where + ".quaternion_wxyz").matrix();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  X.translation() = t;
  return X;
}

Json VectorToJson(const std::vector<double>& values) {
  Json array = Json::array();
  for (const double v : values) array.push_back(v);
  return array;
}

Json MatrixToJson(const Eigen::MatrixXd& m) {
  Json rows = Json::array();
  for (int r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

Eigen::MatrixXd RequireMatrix(const Json& object, const std::string& key, int rows, int cols,
                              const std::string& where) {
  if (!object.contains(key)) throw std::runtime_error(where + ": missing key '" + key + "'");
  const Json& v = object.at(key);
  const std::string name = where + "." + key;
  if (!v.is_array() || static_cast<int>(v.size()) != rows) {
    throw std::runtime_error(name + ": expected " + std::to_string(rows) + " rows");
  }
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r) {
    if (!v[r].is_array() || static_cast<int>(v[r].size()) != cols) {
      throw std::runtime_error(name + "[" + std::to_string(r) + "]: expected " +
                               std::to_string(cols) + " numbers");
    }
    for (int c = 0; c < cols; ++c) {
      if (!v[r][c].is_number() || !std::isfinite(v[r][c].get<double>())) {
        throw std::runtime_error(name + "[" + std::to_string(r) + "][" + std::to_string(c) +
                                 "]: expected a finite number");
      }
      m(r, c) = v[r][c].get<double>();
    }
  }
  return m;
}

Eigen::Isometry3d RequireRigidMatrix(const Json& object, const std::string& key,
                                     const std::string& where) {
  const Eigen::Matrix4d m = RequireMatrix(object, key, 4, 4, where);
  if (m.row(3) != Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)) {
    throw std::runtime_error(where + "." + key + "[3]: expected [0, 0, 0, 1]");
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = calib::ValidatedRotation(m.topLeftCorner<3, 3>(), where + "." + key);
  X.translation() = m.topRightCorner<3, 1>();
  return X;
}

}  // namespace colocate::estimates
