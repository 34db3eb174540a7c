#include "clients/devices/phantom/joint_stream.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace colocate::devices::phantom {
namespace {

std::int64_t NowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A sample's line is under 200 bytes; a longer line than this is not the protocol.
constexpr std::size_t kMaxLineBytes = 4096;

const char* kFieldNames[] = {"t_us", "psi1", "psi2", "psi3", "psi4", "psi5", "psi6", "buttons"};

}  // namespace

std::string FormatJointLine(const JointSample& s) {
  char line[256];
  std::snprintf(line, sizeof line, "%lld %.9f %.9f %.9f %.9f %.9f %.9f %u\n",
                static_cast<long long>(s.t_us), s.psi_rad[0], s.psi_rad[1], s.psi_rad[2],
                s.psi_rad[3], s.psi_rad[4], s.psi_rad[5], s.buttons);
  return line;
}

std::string JointStreamHeader(bool joint3_absolute) {
  return std::string("# colocate-joints 1 joint3=") + (joint3_absolute ? "absolute" : "relative") +
         "\n";
}

std::optional<JointSample> JointStreamParser::ParseLine(const std::string& raw) {
  ++line_number_;
  std::string line = raw;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const auto where = [&] { return source_ + " line " + std::to_string(line_number_); };
  if (line.find_first_not_of(" \t") == std::string::npos) return std::nullopt;
  if (line[line.find_first_not_of(" \t")] == '#') {
    if (line.rfind("# colocate-joints", 0) == 0) {
      if (line_number_ != 1)
        throw JointStreamError(where() + ": the header must be the first line");
      if (line.find("joint3=absolute") != std::string::npos) {
        joint3_absolute_ = true;
      } else if (line.find("joint3=relative") != std::string::npos) {
        joint3_absolute_ = false;
      } else {
        throw JointStreamError(where() + ": header field joint3 must be absolute or relative");
      }
    }
    return std::nullopt;
  }
  std::istringstream in(line);
  std::vector<std::string> fields;
  for (std::string f; in >> f;) fields.push_back(f);
  if (fields.size() != 8) {
    throw JointStreamError(where() + ": expected 8 fields (t_us psi1..psi6 buttons), got " +
                           std::to_string(fields.size()));
  }
  JointSample s;
  const auto number = [&](std::size_t i) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(fields[i].c_str(), &end);
    if (end == fields[i].c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
      throw JointStreamError(where() + ": field " + kFieldNames[i] + " '" + fields[i] +
                             "' is not a finite number");
    }
    return v;
  };
  const auto integer = [&](std::size_t i) {
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(fields[i].c_str(), &end, 10);
    if (end == fields[i].c_str() || *end != '\0' || errno == ERANGE || v < 0) {
      throw JointStreamError(where() + ": field " + kFieldNames[i] + " '" + fields[i] +
                             "' is not a non-negative integer");
    }
    return v;
  };
  s.t_us = integer(0);
  for (std::size_t j = 0; j < 6; ++j) {
    s.psi_rad[j] = number(j + 1);
    if (std::abs(s.psi_rad[j]) > 4 * 3.14159265358979323846) {
      throw JointStreamError(where() + ": field " + kFieldNames[j + 1] + " " + fields[j + 1] +
                             " rad is beyond two turns: not a joint reading in radians");
    }
  }
  const long long buttons = integer(7);
  if (buttons > 0xffffffffLL) {
    throw JointStreamError(where() + ": field buttons '" + fields[7] +
                           "' is wider than a 32-bit mask");
  }
  s.buttons = static_cast<unsigned>(buttons);
  if (samples_ > 0 && s.t_us <= last_t_us_) {
    throw JointStreamError(where() + ": field t_us " + fields[0] + " does not increase (previous " +
                           std::to_string(last_t_us_) + ")");
  }
  last_t_us_ = s.t_us;
  s.index = samples_++;
  return s;
}

std::vector<JointSample> JointStreamParser::Feed(const char* data, std::size_t size,
                                                 std::int64_t arrival_us) {
  partial_.append(data, size);
  std::vector<JointSample> out;
  std::size_t start = 0;
  const auto too_long = [&] {
    return JointStreamError(source_ + " line " + std::to_string(line_number_ + 1) +
                            ": longer than " + std::to_string(kMaxLineBytes) +
                            " bytes without a newline");
  };
  for (std::size_t nl; (nl = partial_.find('\n', start)) != std::string::npos; start = nl + 1) {
    // The same limit for a finished line as for an unfinished one, so that the verdict does not
    // depend on where the reads cut the stream.
    if (nl - start > kMaxLineBytes) throw too_long();
    if (auto s = ParseLine(partial_.substr(start, nl - start))) {
      s->arrival_us = arrival_us;
      out.push_back(*s);
    }
  }
  partial_.erase(0, start);
  if (partial_.size() > kMaxLineBytes) throw too_long();
  return out;
}

void JointStreamParser::Finish() const {
  if (partial_.find_first_not_of(" \t\r") != std::string::npos) {
    throw JointStreamError(source_ + " line " + std::to_string(line_number_ + 1) +
                           ": cut short (no newline at the end)");
  }
}

JointStreamSource::JointStreamSource(const std::string& spec) : spec_(spec), parser_(spec) {
  const auto colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string rest = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (colon == std::string::npos || rest.empty()) {
    throw JointStreamError("PHANToM source '" + spec +
                           "': expected stream:PATH, tcp:127.0.0.1:PORT or file:LOG");
  }
  if (kind == "stream" || kind == "file") {
    fd_ = ::open(rest.c_str(), O_RDONLY | O_CLOEXEC | (kind == "stream" ? O_NONBLOCK : 0));
    if (fd_ < 0) {
      throw JointStreamError("PHANToM source '" + spec + "': cannot open " + rest + ": " +
                             std::strerror(errno));
    }
    is_file_ = kind == "file";
    struct stat st {};
    is_fifo_ = kind == "stream" && ::fstat(fd_, &st) == 0 && S_ISFIFO(st.st_mode);
  } else if (kind == "tcp") {
    const auto port_colon = rest.rfind(':');
    const std::string host = rest.substr(0, port_colon);
    if (port_colon == std::string::npos || host != "127.0.0.1") {
      throw JointStreamError(
          "PHANToM source '" + spec +
          "': the joint stream is read from 127.0.0.1 only (tcp:127.0.0.1:PORT)");
    }
    const std::string port_text = rest.substr(port_colon + 1);
    char* end = nullptr;
    const long port = std::strtol(port_text.c_str(), &end, 10);
    if (port_text.empty() || *end != '\0' || port < 1 || port > 65535) {
      throw JointStreamError("PHANToM source '" + spec + "': port '" + port_text +
                             "' is not 1..65535");
    }
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd_ < 0 || ::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
      const std::string reason = std::strerror(errno);
      if (fd_ >= 0) ::close(fd_);
      fd_ = -1;
      throw JointStreamError("PHANToM source '" + spec + "': cannot connect: " + reason);
    }
  } else {
    throw JointStreamError("PHANToM source '" + spec + "': unknown kind '" + kind +
                           "' (stream, tcp or file)");
  }
}

JointStreamSource::~JointStreamSource() {
  if (fd_ >= 0) ::close(fd_);
}

std::vector<JointSample> JointStreamSource::Read(std::chrono::milliseconds timeout) {
  if (at_end_) return {};
  if (!is_file_) {
    pollfd p{fd_, POLLIN, 0};
    int ready;
    do {
      ready = ::poll(&p, 1, static_cast<int>(timeout.count()));
    } while (ready < 0 && errno == EINTR);
    if (ready <= 0) return {};
  }
  char buffer[8192];
  ssize_t n;
  do {
    n = ::read(fd_, buffer, sizeof buffer);
  } while (n < 0 && errno == EINTR);
  if (n < 0 && errno == EAGAIN) return {};
  if (n < 0) {
    throw JointStreamClosed("PHANToM source '" + spec_ + "': read failed: " + std::strerror(errno));
  }
  if (n == 0) {
    if (is_file_) {
      at_end_ = true;
      parser_.Finish();
      return {};
    }
    if (is_fifo_ && !seen_data_) {
      // Every writer left before sending anything (an adapter restarted): wait for the next.
      if (timeout.count() > 0) ::poll(nullptr, 0, static_cast<int>(timeout.count()));
      return {};
    }
    throw JointStreamClosed("PHANToM source '" + spec_ +
                            "': the sender closed the stream (arm adapter stopped?)");
  }
  seen_data_ = true;
  return parser_.Feed(buffer, static_cast<std::size_t>(n), NowUs());
}

}  // namespace colocate::devices::phantom
