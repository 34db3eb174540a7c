#include "clients/devices/fastrak/fastrak_device.hpp"

#include <algorithm>
#include <chrono>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace colocate::devices::fastrak {
namespace {

constexpr const char* kLogMagic = "colocate-fastrak-log 1";

std::string StationList(const std::array<bool, 4>& stations) {
  std::string out;
  for (int s = 1; s <= 4; ++s) {
    if (!stations[static_cast<std::size_t>(s - 1)]) continue;
    if (!out.empty()) out += ",";
    out += std::to_string(s);
  }
  return out;
}

}  // namespace

std::int64_t NowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string LogHeader(const FastrakConfig& config) {
  return std::string(kLogMagic) + " units=" + (config.units == Units::kInches ? "in" : "cm") +
         " format=" + (config.format == Format::kAscii ? "ascii" : "binary") + " orientation=" +
         (config.orientation == OrientationItem::kEuler ? "euler" : "quaternion") +
         " stations=" + StationList(config.stations) + " stylus=" + (config.stylus ? "1" : "0");
}

FastrakConfig ParseLogHeader(const std::string& line, const std::string& path) {
  if (line.rfind(kLogMagic, 0) != 0) {
    throw std::runtime_error("Fastrak log " + path + ": not a byte log (the first line is not '" +
                             kLogMagic + " ...')");
  }
  FastrakConfig config;
  std::istringstream in(line.substr(std::string(kLogMagic).size()));
  std::string field;
  const auto bad = [&](const std::string& why) {
    return std::runtime_error("Fastrak log " + path + ": header field '" + field + "': " + why);
  };
  while (in >> field) {
    const auto eq = field.find('=');
    if (eq == std::string::npos) throw bad("expected key=value");
    const std::string key = field.substr(0, eq), value = field.substr(eq + 1);
    if (key == "units" && (value == "in" || value == "cm")) {
      config.units = value == "in" ? Units::kInches : Units::kCentimetres;
    } else if (key == "format" && (value == "ascii" || value == "binary")) {
      config.format = value == "ascii" ? Format::kAscii : Format::kBinary;
    } else if (key == "orientation" && (value == "euler" || value == "quaternion")) {
      config.orientation =
          value == "euler" ? OrientationItem::kEuler : OrientationItem::kQuaternion;
    } else if (key == "stylus" && (value == "0" || value == "1")) {
      config.stylus = value == "1";
    } else if (key == "stations") {
      config.stations = {false, false, false, false};
      std::istringstream list(value);
      std::string s;
      while (std::getline(list, s, ',')) {
        if (s.size() != 1 || s[0] < '1' || s[0] > '4') throw bad("stations are 1..4");
        config.stations[static_cast<std::size_t>(s[0] - '1')] = true;
      }
    } else {
      throw bad("unknown key or value");
    }
  }
  try {
    config.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("Fastrak log " + path + ": " + e.what());
  }
  return config;
}

FastrakByteLog::FastrakByteLog(const std::string& path, const FastrakConfig& config)
    : out_(path, std::ios::binary | std::ios::trunc), path_(path) {
  if (!out_) throw std::runtime_error("Fastrak log " + path + ": cannot create the file");
  out_ << LogHeader(config) << "\n";
  out_.flush();
}

void FastrakByteLog::Append(const std::string& bytes, std::int64_t arrival_us) {
  char head[12];
  const auto t = static_cast<std::uint64_t>(arrival_us);
  const auto n = static_cast<std::uint32_t>(bytes.size());
  for (int i = 0; i < 8; ++i) head[i] = static_cast<char>((t >> (8 * i)) & 0xff);
  for (int i = 0; i < 4; ++i) head[8 + i] = static_cast<char>((n >> (8 * i)) & 0xff);
  out_.write(head, sizeof head);
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out_.flush();
  if (!out_) throw std::runtime_error("Fastrak log " + path_ + ": write failed");
}

FastrakLog ReadFastrakLog(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("Fastrak log " + path + ": cannot open the file");
  std::string header;
  std::getline(in, header);
  FastrakLog log;
  log.config = ParseLogHeader(header, path);
  FastrakParser parser(log.config);
  while (true) {
    unsigned char head[12];
    in.read(reinterpret_cast<char*>(head), sizeof head);
    if (in.gcount() == 0) break;
    if (in.gcount() != static_cast<std::streamsize>(sizeof head)) {
      log.truncated = true;
      break;
    }
    std::uint64_t t = 0;
    std::uint32_t n = 0;
    for (int i = 7; i >= 0; --i) t = (t << 8) | head[i];
    for (int i = 3; i >= 0; --i) n = (n << 8) | head[8 + i];
    std::string bytes(n, '\0');
    in.read(bytes.data(), n);
    bytes.resize(static_cast<std::size_t>(in.gcount()));
    for (auto& r : parser.Feed(bytes.data(), bytes.size(), static_cast<std::int64_t>(t))) {
      log.records.push_back(r);
    }
    if (bytes.size() != n) {
      log.truncated = true;
      break;
    }
  }
  log.stats = parser.stats();
  return log;
}

FastrakDevice::FastrakDevice(const std::string& path, const FastrakDeviceOptions& options)
    : options_(options), port_(SerialPort::Open(path, options.serial)), parser_(options.config) {
  if (!options_.byte_log_path.empty()) {
    log_ = std::make_unique<FastrakByteLog>(options_.byte_log_path, options_.config);
  }
  for (const std::string& command : ConfigurationCommands(options_.config)) port_.Write(command);
  // Whatever arrives while the device applies the commands is of the old configuration.
  const auto until = std::chrono::steady_clock::now() + options_.settle;
  while (std::chrono::steady_clock::now() < until) {
    const std::string junk = port_.Read(std::chrono::milliseconds(10));
    if (log_ && !junk.empty()) log_->Append(junk, NowUs());
  }
}

std::vector<FastrakRecord> FastrakDevice::ReadChunk(std::chrono::milliseconds timeout) {
  const std::string bytes = port_.Read(timeout);
  if (bytes.empty()) return {};
  const std::int64_t now = NowUs();
  if (log_) log_->Append(bytes, now);
  return parser_.Feed(bytes.data(), bytes.size(), now);
}

std::vector<FastrakRecord> FastrakDevice::Poll() {
  port_.Write(std::string(1, kPollCommand));
  std::array<bool, 4> missing = options_.config.stations;
  std::vector<FastrakRecord> out;
  const auto deadline = std::chrono::steady_clock::now() + options_.reply_timeout;
  while (std::any_of(missing.begin(), missing.end(), [](bool m) { return m; })) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      std::string names;
      for (int s = 1; s <= 4; ++s) {
        if (missing[static_cast<std::size_t>(s - 1)]) names += " " + std::to_string(s);
      }
      throw FastrakTimeout("Fastrak on " + port_.path() + ": no record from station(s)" + names +
                           " within " + std::to_string(options_.reply_timeout.count()) +
                           " ms of a poll (device not answering)");
    }
    for (auto& r : ReadChunk(left)) {
      missing[static_cast<std::size_t>(r.station - 1)] = false;
      out.push_back(r);
    }
  }
  return out;
}

void FastrakDevice::StartContinuous() { port_.Write(std::string(1, kContinuousOn)); }
void FastrakDevice::StopContinuous() { port_.Write(std::string(1, kContinuousOff)); }

std::vector<FastrakRecord> FastrakDevice::Read(std::chrono::milliseconds timeout) {
  return ReadChunk(timeout);
}

}  // namespace colocate::devices::fastrak
