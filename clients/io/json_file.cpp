#include "clients/io/json_file.hpp"

#include <cmath>
#include <stdexcept>

#include "clients/io/csv_table.hpp"

namespace colocate::io {

Json ReadJsonFile(const std::string& path) {
  const std::string text = ReadWholeFile(path);
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw std::runtime_error(path + ": not valid JSON: " + e.what());
  }
}

void WriteJsonFile(const std::string& path, const Json& value) {
  WriteFileAtomically(path, value.dump(2) + "\n");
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

}  // namespace colocate::io
