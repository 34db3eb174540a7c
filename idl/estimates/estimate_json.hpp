#pragma once

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

// The JSON vocabulary of the stored result forms (idl/estimates): what the server stores as a
// result's estimate, what it publishes from, and what the command line writes as RESULT.json.
// Every accessor's error names the place: "<where>.key: <reason>".
namespace colocate::estimates {

// Insertion-ordered, so files read in the order they were written ("j" before "d_mm").
using Json = nlohmann::ordered_json;

// The version every form written by this build carries under "version". A form without the
// key is version 1 (what earlier builds wrote); readers accept 1..kFormVersion.
inline constexpr int kFormVersion = 1;

// The form's version: 1 when `form` has no "version" key; throws std::runtime_error
// "<where>.version: ..." for a non-integer or a version outside 1..kFormVersion.
int RequireFormVersion(const Json& form, const std::string& where);

// Throws std::runtime_error "<where>: unknown key 'k' (known: a, b, ...)" for any key of the
// object `value` that is not in `known`, and "<where>: expected an object" for a non-object.
void RejectUnknownKeys(const Json& value, std::initializer_list<std::string_view> known,
                       const std::string& where);

// Typed accessors with errors naming the place: "<where>.key: ...".
double RequireNumber(const Json& object, const std::string& key, const std::string& where);
std::string RequireString(const Json& object, const std::string& key, const std::string& where);
// A JSON array of exactly three finite numbers.
Eigen::Vector3d RequireVector3(const Json& object, const std::string& key,
                               const std::string& where);
Json Vector3ToJson(const Eigen::Vector3d& v);
Json VectorToJson(const std::vector<double>& values);

// A pose X_parent_child as {"translation_mm": [x, y, z], "quaternion_wxyz": [w, x, y, z]}.
Json PoseToJson(const Eigen::Isometry3d& X);
// Reads that form (an optional "std_dev" member is allowed and ignored); refuses other keys, a
// missing member, non-numbers and a non-unit quaternion, naming `where`.
Eigen::Isometry3d PoseFromJson(const Json& object, const std::string& where);

// A matrix as an array of rows.
Json MatrixToJson(const Eigen::MatrixXd& m);
// An array of `rows` arrays of `cols` finite numbers; errors name "<where>.key".
Eigen::MatrixXd RequireMatrix(const Json& object, const std::string& key, int rows, int cols,
                              const std::string& where);
// A rigid transform from a 4x4 matrix under `key` (rows): the rotation block a proper rotation
// (calib::ValidatedRotation), the last row 0 0 0 1. Throws std::runtime_error naming
// "<where>.<key>".
Eigen::Isometry3d RequireRigidMatrix(const Json& object, const std::string& key,
                                     const std::string& where);

}  // namespace colocate::estimates
