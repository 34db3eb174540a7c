// `colocate acquire`: a stage's samples taken straight from the devices (a Fastrak on a serial
// line or its byte log), each when the device is held still, recorded through the Recorder (each
// durable before the next is taken), then solved on the server.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "calib/geometry/rotation.hpp"
#include "clients/acquire/stillness.hpp"
#include "clients/cli/commands.hpp"
#include "clients/cli/service_options.hpp"
#include "clients/devices/fastrak/fastrak_device.hpp"
#include "clients/io/pose_record.hpp"
#include "clients/lib/recorder.hpp"
#include "clients/lib/solve_client.hpp"
#include "clients/lib/status_names.hpp"
#include "idl/cli/args.hpp"
#include "storage/names.hpp"

namespace colocate::cli {
namespace {

namespace fastrak = devices::fastrak;
using nlohmann::json;

const char* kUsage =
    "colocate acquire --kind phantom-grid|screen|tracker-link|pivot|touch|eye-alignment|world\n"
    "       --session NAME [--user U] [--app A] [--eye left|right]\n"
    "       [--tracker fastrak:DEVICE[,baud=B,units=cm|in,format=ascii|binary,station=N]"
    "|fastrak-log:FILE]\n"
    "       [--head-station N] [--phantom stream:PATH|tcp:127.0.0.1:PORT|file:LOG]\n"
    "       --auto [--min-samples N] [--max-samples N] [--still-mm MM] [--still-deg DEG]\n"
    "       [--still-s S] [--json] [--domain N] [--timeout-s T] [--profiles FILE]";

const char* kDescription =
    "Acquires a stage's samples from the devices and records them on the server, each one\n"
    "durable (acknowledged by the server) before the next is taken: a crash of either side\n"
    "loses nothing, and running the same command again resumes the session (numbering on from\n"
    "the server's highest stored sample). A sample is taken when the device is held still:\n"
    "every record of the last --still-s seconds of records (counted at the device's rate,\n"
    "--rate-hz, default 120 / stations: the record stream decides, not the clock) within\n"
    "--still-mm of their mean and --still-deg of their mean rotation. One hold gives one\n"
    "sample; move on to take the next. Guidance is printed after each sample (what coverage is\n"
    "still missing); --json prints one JSON event per line instead (start, sample, guidance,\n"
    "device-error, solved, end).\n"
    "The tracker is configured to send `units` and `format` as given (default cm, ascii,\n"
    "station 1, quaternions; orientation=euler for Euler angles) and read in continuous mode;\n"
    "fastrak-log:FILE decodes a byte log recorded with --byte-log instead.\n"
    "--auto ends when the stage's requirement is met, never before --min-samples and at\n"
    "--max-samples, then solves on the server. Kinds acquired so far: pivot (raw tracker\n"
    "readings, corrected by the server with the active tracker result; --pre-corrected sends\n"
    "them as given). Requirement for pivot: the rotations' spread about their least-turned axis\n"
    "(the solve's own measure) at least --min-spread-deg (default 15).\n"
    "Exit codes as for `colocate solve`: 0 solved and active, 3 stored as a candidate, 1 an\n"
    "error (a device lost before the requirement was met: what was recorded is kept), 2 usage.";

// --tracker parsed.
struct TrackerSpec {
  bool log = false;
  std::string path;
  fastrak::FastrakDeviceOptions options;
  int station = 1;
};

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

// The records of one station, live or from a log.
class TrackerSource {
 public:
  TrackerSource(const TrackerSpec& spec, std::chrono::milliseconds silence)
      : spec_(spec), silence_(silence) {
    if (spec.log) {
      log_ = fastrak::ReadFastrakLog(spec.path);
      if (!log_.config.stations[static_cast<std::size_t>(spec.station - 1)]) {
        throw std::runtime_error("Fastrak log " + spec.path + ": station " +
                                 std::to_string(spec.station) + " was not recorded");
      }
    } else {
      device_ = std::make_unique<fastrak::FastrakDevice>(spec.path, spec.options);
      device_->StartContinuous();
    }
  }
  ~TrackerSource() {
    try {
      if (device_) device_->StopContinuous();
    } catch (const std::exception&) {  // the line may be gone
    }
  }
  int enabled_stations() const {
    return (spec_.log ? log_.config : spec_.options.config).EnabledStationCount();
  }
  bool at_end() const { return spec_.log && next_ >= log_.records.size(); }
  // The next records of the station. Throws SerialDisconnected, or FastrakTimeout when nothing
  // decodable arrived for `silence`.
  std::vector<fastrak::FastrakRecord> Next() {
    std::vector<fastrak::FastrakRecord> out;
    if (spec_.log) {
      for (; next_ < log_.records.size() && out.size() < 256; ++next_) {
        if (log_.records[next_].station == spec_.station) out.push_back(log_.records[next_]);
      }
      return out;
    }
    const auto deadline = std::chrono::steady_clock::now() + silence_;
    while (out.empty()) {
      if (std::chrono::steady_clock::now() > deadline) {
        throw fastrak::FastrakTimeout("Fastrak on " + spec_.path + ": no record for " +
                                      std::to_string(silence_.count()) +
                                      " ms (device stopped answering)");
      }
      for (auto& r : device_->Read(std::chrono::milliseconds(200))) {
        if (r.station == spec_.station) out.push_back(r);
      }
    }
    return out;
  }

 private:
  TrackerSpec spec_;
  std::chrono::milliseconds silence_;
  std::unique_ptr<fastrak::FastrakDevice> device_;
  fastrak::FastrakLog log_;
  std::size_t next_ = 0;
};

// Prints events as JSON lines or as text.
class Events {
 public:
  explicit Events(bool as_json) : json_(as_json) {}
  void Emit(const std::string& name, json fields, const std::string& text) {
    if (json_) {
      fields["event"] = name;
      std::cout << fields.dump() << std::endl;
    } else {
      std::cout << text << std::endl;
    }
  }

 private:
  bool json_;
};

std::string Fixed(double v, int digits = 1) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

}  // namespace

int RunAcquireCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithServiceOptions({
      {"kind", "KIND", "phantom-grid, screen, tracker-link, pivot, touch, eye-alignment, world"},
      {"session", "NAME", "the session's name: running again with the same one resumes it"},
      {"user", "U", "the user the measurements are of"},
      {"app", "A", "the application"},
      {"eye", "left|right", "eye-alignment: which eye"},
      {"tracker", "SPEC",
       "fastrak:DEVICE[,baud=B,units=cm|in,format=ascii|binary,orientation=euler|quaternion,"
       "station=N] or fastrak-log:FILE"},
      {"head-station", "N", "eye-alignment: the head receiver's station"},
      {"phantom", "SOURCE", "the arm's joint stream: stream:PATH, tcp:127.0.0.1:PORT, file:LOG"},
      {"auto", "", "non-interactive: samples on stillness only, ends by itself, solves"},
      {"min-samples", "N", "never end before N samples (default 12)"},
      {"max-samples", "N", "end at N samples (default 60)"},
      {"still-mm", "MM", "stillness: position bound, mm (default 1)"},
      {"still-deg", "DEG", "stillness: rotation bound, degrees (default 0.5)"},
      {"still-s", "S", "stillness: how long, in seconds of records (default 0.5)"},
      {"rate-hz", "HZ", "records per second of the station (default 120 / enabled stations)"},
      {"min-spread-deg", "DEG",
       "pivot: the rotation spread required, RMS about the least-turned axis (default 15; the "
       "solve refuses below 10)"},
      {"pre-corrected", "", "pivot: send the readings as corrected ones (no upstream tracker)"},
      {"byte-log", "FILE", "keep every byte the tracker sent, for fastrak-log:FILE later"},
      {"device-timeout-s", "S", "a tracker silent this long is an error (default 3)"},
      {"device", "NAME", "the measuring device as the session stores it (default tracker)"},
      {"no-solve", "", "record only: end without solving (solve later with `colocate solve`)"},
      {"json", "", "one JSON event per line"},
  });
  const Args args(argv, specs);
  if (PrintHelpIfAsked(args, kUsage, kDescription, specs)) return 0;
  RequireNoPositional(args);
  storage::MeasurementKind kind;
  try {
    kind = storage::ParseMeasurementKind(args.Required("kind"), "--kind");
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  if (kind != storage::MeasurementKind::kPivot) {
    throw UsageError(std::string("acquire --kind ") + storage::ToString(kind) +
                     ": not acquired from devices yet (pivot is); record its files with "
                     "`colocate record`");
  }
  if (!args.Has("auto")) {
    throw UsageError(
        "acquire: the interactive mode (Enter, stylus button) is not built yet; "
        "give --auto");
  }
  if (!args.Has("tracker")) throw UsageError("acquire --kind pivot needs --tracker");
  if (args.Has("phantom") || args.Has("head-station") || args.Has("eye")) {
    throw UsageError("--phantom, --head-station and --eye do not apply to --kind pivot");
  }
  TrackerSpec tracker = ParseTrackerSpec(args.Required("tracker"));
  tracker.options.byte_log_path = args.Get("byte-log", "");
  const long min_samples = args.Integer("min-samples", 12);
  const long max_samples = args.Integer("max-samples", 60);
  if (min_samples < 3 || max_samples < min_samples || max_samples > 100000) {
    throw UsageError("--min-samples must be at least 3 and --max-samples at least it, got " +
                     std::to_string(min_samples) + " and " + std::to_string(max_samples));
  }
  acquire::StillnessOptions still;
  still.position_mm = args.Number("still-mm", 1.0);
  still.rotation_rad = calib::DegToRad(args.Number("still-deg", 0.5));
  still.duration_s = args.Number("still-s", 0.5);
  const double min_spread_rad = calib::DegToRad(args.Number("min-spread-deg", 15.0));
  const double device_timeout_s = args.Number("device-timeout-s", 3.0);
  if (!(device_timeout_s > 0)) throw UsageError("--device-timeout-s must be positive");
  Events events(args.Has("json"));

  client::RecordSession session;
  session.session = args.Required("session");
  session.kind = kind;
  session.workbench = WorkbenchFrom(args);
  session.device = args.Get("device", "tracker");
  session.user = args.Get("user", "");
  session.application = args.Get("app", "");
  session.client = "colocate-acquire";
  const bool raw = !args.Has("pre-corrected");

  const auto timeout = TimeoutFrom(args);
  client::Connection connection(ConnectionOptionsFrom(args, "acquire"));
  client::RecorderOptions recorder_options;
  recorder_options.batch_size = 1;
  recorder_options.server_timeout = timeout;
  recorder_options.ack_timeout = std::min(timeout, std::chrono::milliseconds(5000));
  client::Recorder recorder(connection, recorder_options);
  const std::int64_t resumed_from = recorder.MaxDurableSeq(session) + 1;
  std::int64_t next_seq = resumed_from;

  std::unique_ptr<TrackerSource> source;
  try {
    source = std::make_unique<TrackerSource>(
        tracker, std::chrono::milliseconds(static_cast<long>(device_timeout_s * 1000)));
  } catch (const std::exception& e) {
    events.Emit("device-error", {{"message", e.what()}}, std::string("device: ") + e.what());
    std::cerr << "colocate acquire: " << e.what() << "\n";
    return 1;
  }
  still.records_per_second = args.Number("rate-hz", 120.0 / source->enabled_stations());
  acquire::StillnessDetector detector(still);
  events.Emit("start",
              {{"kind", storage::ToString(kind)},
               {"session", session.session},
               {"tracker", tracker.path},
               {"resumed_from_seq", resumed_from},
               {"window_records", still.WindowRecords()}},
              std::string("acquiring ") + storage::ToString(kind) + " into session '" +
                  session.session + "' from " + tracker.path +
                  (resumed_from > 0
                       ? " (resuming after " + std::to_string(resumed_from) + " durable samples)"
                       : "") +
                  ": hold the stylus still on the divot, then tilt it to the next pose");

  std::vector<Eigen::Isometry3d> taken;
  const auto requirement_met = [&](const acquire::PivotCoverage& c) {
    return c.rotation_spread_rad >= min_spread_rad;
  };
  std::string stop_error;
  bool met = false;
  try {
    while (next_seq < max_samples && !(met && next_seq >= min_samples)) {
      if (source->at_end()) break;
      for (const fastrak::FastrakRecord& r : source->Next()) {
        const auto sample = detector.Add(r.X_transmitter_receiver(), r.index, r.arrival_us);
        if (!sample) continue;
        wire::WireSample w;
        w.seq = next_seq;
        w.recorded_us = sample->last_arrival_us;
        w.data = storage::PivotPose{io::ToPoseRecord(sample->X_mean), raw};
        const client::RecordReport report = recorder.Record(session, {w});
        if (!report.complete()) {
          throw std::runtime_error("the server did not acknowledge sample " +
                                   std::to_string(next_seq) + ": " + report.ToString());
        }
        ++next_seq;
        taken.push_back(sample->X_mean);
        const acquire::PivotCoverage c = acquire::PivotCoverageOf(taken);
        met = requirement_met(c);
        events.Emit("sample",
                    {{"seq", w.seq},
                     {"count", next_seq},
                     {"first_record", sample->first_index},
                     {"last_record", sample->last_index},
                     {"deviation_mm", sample->max_position_deviation_mm},
                     {"deviation_deg", calib::RadToDeg(sample->max_rotation_deviation_rad)},
                     {"spread_deg", calib::RadToDeg(c.rotation_spread_rad)},
                     {"max_angle_deg", calib::RadToDeg(c.max_angle_rad)},
                     {"durable", true}},
                    "sample " + std::to_string(next_seq) + " durable (held within " +
                        Fixed(sample->max_position_deviation_mm, 2) + " mm over " +
                        std::to_string(sample->records) + " records); spread " +
                        Fixed(calib::RadToDeg(c.rotation_spread_rad)) + " of " +
                        Fixed(calib::RadToDeg(min_spread_rad)) + " degrees");
        std::string advice;
        if (!met && c.max_angle_rad < min_spread_rad) {
          advice = "tilt the stylus further from the poses so far (widest angle " +
                   Fixed(calib::RadToDeg(c.max_angle_rad)) + " degrees)";
        } else if (!met) {
          advice = "turn the stylus about another axis, or twist it about its own (spread " +
                   Fixed(calib::RadToDeg(c.rotation_spread_rad)) + " of " +
                   Fixed(calib::RadToDeg(min_spread_rad)) + " degrees about the least-turned axis)";
        } else if (next_seq < min_samples) {
          advice = "coverage met; " + std::to_string(min_samples - next_seq) +
                   " more sample(s) before --min-samples";
        } else {
          advice = "requirement met";
        }
        events.Emit("guidance", {{"message", advice}}, "  " + advice);
        if (next_seq >= max_samples || (met && next_seq >= min_samples)) break;
      }
    }
  } catch (const devices::SerialError& e) {
    stop_error = e.what();
  } catch (const std::runtime_error& e) {
    stop_error = e.what();
  }
  source.reset();
  const bool enough = next_seq >= min_samples &&
                      (met || next_seq >= max_samples || (stop_error.empty() && tracker.log));
  if (!stop_error.empty() || !enough) {
    const std::string why =
        !stop_error.empty() ? stop_error : "the log ended before --min-samples were taken";
    events.Emit("device-error",
                {{"message", why}, {"durable_samples", next_seq}, {"session", session.session}},
                "stopped: " + why);
    std::cerr << "colocate acquire: " << why << "; " << next_seq
              << " sample(s) are durable in session '" << session.session
              << "': run the same command again to resume\n";
    if (!enough) return 1;
  }

  if (args.Has("no-solve")) {
    events.Emit("end", {{"samples", next_seq}, {"session", session.session}},
                std::to_string(next_seq) + " sample(s) durable in session '" + session.session +
                    "'; solve with `colocate solve --kind pivot --session " + session.session +
                    "`");
    return 0;
  }
  client::SolveClient solver(connection);
  client::SolveSpec spec;
  spec.kind = storage::ResultKind::kPivot;
  spec.sessions = {session.session};
  spec.workbench = session.workbench;
  spec.user = session.user;
  spec.application = session.application;
  const client::SolveOutcome outcome = solver.Solve(spec, timeout);
  json metrics = json::object();
  for (const auto& [name, value] : outcome.metrics) metrics[name] = value;
  events.Emit("solved",
              {{"status", client::StatusName(outcome.status)},
               {"message", outcome.message},
               {"result_id", outcome.result_id},
               {"lifecycle", client::LifecycleName(outcome.lifecycle)},
               {"lifecycle_reason", outcome.lifecycle_reason},
               {"metrics", metrics},
               {"samples", next_seq}},
              "pivot: " + outcome.ToString());
  if (!outcome.ok()) {
    std::cerr << "colocate acquire: the server refused the solve ("
              << client::StatusName(outcome.status) << "): " << outcome.message << "\n";
    return 1;
  }
  if (outcome.lifecycle != LIFECYCLE_ACTIVE) {
    std::cerr << "colocate acquire: result " << outcome.result_id
              << " was kept as a candidate: " << outcome.lifecycle_reason << "\n";
    return 3;
  }
  return 0;
}

}  // namespace colocate::cli
