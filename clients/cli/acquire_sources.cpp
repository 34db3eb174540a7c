#include "clients/cli/acquire_sources.hpp"

#include "clients/cli/acquire_live.hpp"

#include <iostream>
#include <sstream>

#include "idl/cli/args.hpp"

namespace colocate::cli {

namespace fastrak = devices::fastrak;
using nlohmann::json;

TrackerSpec ParseTrackerSpec(const std::string& text) {
  TrackerSpec spec;
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  if (colon == std::string::npos || (kind != "fastrak" && kind != "fastrak-log")) {
    throw UsageError("--tracker must be fastrak:DEVICE[,key=value...] or fastrak-log:FILE, got '" +
                     text + "'");
  }
  std::stringstream parts(text.substr(colon + 1));
  std::getline(parts, spec.path, ',');
  if (spec.path.empty()) throw UsageError("--tracker " + text + ": the device or file is missing");
  spec.log = kind == "fastrak-log";
  fastrak::FastrakConfig& c = spec.options.config;
  for (std::string kv; std::getline(parts, kv, ',');) {
    if (spec.log)
      throw UsageError("--tracker fastrak-log:FILE takes no options (the log's header has them)");
    const auto eq = kv.find('=');
    const std::string key = kv.substr(0, eq),
                      value = eq == std::string::npos ? "" : kv.substr(eq + 1);
    const auto bad = [&](const std::string& allowed) {
      return UsageError("--tracker " + key + "=" + value + ": must be " + allowed);
    };
    if (key == "units") {
      if (value != "cm" && value != "in") throw bad("cm or in");
      c.units = value == "in" ? fastrak::Units::kInches : fastrak::Units::kCentimetres;
    } else if (key == "format") {
      if (value != "ascii" && value != "binary") throw bad("ascii or binary");
      c.format = value == "binary" ? fastrak::Format::kBinary : fastrak::Format::kAscii;
    } else if (key == "orientation") {
      if (value != "euler" && value != "quaternion") throw bad("euler or quaternion");
      c.orientation = value == "euler" ? fastrak::OrientationItem::kEuler
                                       : fastrak::OrientationItem::kQuaternion;
    } else if (key == "station") {
      if (value.size() != 1 || value[0] < '1' || value[0] > '4') throw bad("1..4");
      spec.station = value[0] - '0';
    } else if (key == "baud") {
      try {
        spec.options.serial.baud = std::stoi(value);
      } catch (const std::exception&) {
        throw bad("a number of bits per second");
      }
    } else {
      throw UsageError("--tracker: unknown option '" + key +
                       "' (baud, units, format, orientation, station)");
    }
  }
  c.stations = {false, false, false, false};
  c.stations[static_cast<std::size_t>(spec.station - 1)] = true;
  return spec;
}

TrackerSource::TrackerSource(const TrackerSpec& spec, std::chrono::milliseconds silence)
    : spec_(spec), silence_(silence), last_record_(std::chrono::steady_clock::now()) {
  if (spec.log) {
    log_ = fastrak::ReadFastrakLog(spec.path);
    for (const int s : {spec.station, spec.extra_station}) {
      if (s > 0 && !log_.config.stations[static_cast<std::size_t>(s - 1)]) {
        throw std::runtime_error("Fastrak log " + spec.path + ": station " + std::to_string(s) +
                                 " was not recorded");
      }
    }
  } else {
    device_ = std::make_unique<fastrak::FastrakDevice>(spec.path, spec.options);
    device_->StartContinuous();
    last_record_ = std::chrono::steady_clock::now();
  }
}

TrackerSource::~TrackerSource() {
  try {
    if (device_) device_->StopContinuous();
  } catch (const std::exception&) {  // the line may be gone
  }
}

int TrackerSource::enabled_stations() const {
  return (spec_.log ? log_.config : spec_.options.config).EnabledStationCount();
}

bool TrackerSource::at_end() const { return spec_.log && next_ >= log_.records.size(); }

std::vector<fastrak::FastrakRecord> TrackerSource::Next(std::chrono::milliseconds wait) {
  std::vector<fastrak::FastrakRecord> out;
  if (spec_.log) {
    for (; next_ < log_.records.size() && out.size() < 256; ++next_) {
      if (spec_.Wanted(log_.records[next_].station)) out.push_back(log_.records[next_]);
    }
    return out;
  }
  for (auto& r : device_->Read(wait)) {
    if (spec_.Wanted(r.station)) out.push_back(r);
  }
  const auto now = std::chrono::steady_clock::now();
  if (!out.empty()) {
    last_record_ = now;
  } else if (now - last_record_ > silence_) {
    throw fastrak::FastrakTimeout("Fastrak on " + spec_.path + ": no record for " +
                                  std::to_string(silence_.count()) +
                                  " ms (device stopped answering)");
  }
  return out;
}

void Events::Emit(const std::string& name, json fields, const std::string& text) {
  if (json_) {
    fields["event"] = name;
    std::cout << fields.dump() << std::endl;
  } else {
    if (live_ != nullptr) live_->Clear();
    std::cout << text << std::endl;
    if (live_ != nullptr) live_->Redraw();
  }
}

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace colocate::cli
