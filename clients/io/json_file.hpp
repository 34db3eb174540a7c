#pragma once

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace colocate::io {

// Insertion-ordered, so files read in the order they were written ("j" before "d_mm").
using Json = nlohmann::ordered_json;

// Reads and parses a JSON file. Throws std::runtime_error naming the file and the parse error.
Json ReadJsonFile(const std::string& path);
// Writes pretty-printed JSON atomically (temporary file, then rename).
void WriteJsonFile(const std::string& path, const Json& value);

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

// A pose X_parent_child as {"translation_mm": [x, y, z], "quaternion_wxyz": [w, x, y, z]}.
Json PoseToJson(const Eigen::Isometry3d& X);
// Reads that form (an optional "std_dev" member is allowed and ignored); refuses other keys, a
// missing member, non-numbers and a non-unit quaternion, naming `where`.
Eigen::Isometry3d PoseFromJson(const Json& object, const std::string& where);

}  // namespace colocate::io
