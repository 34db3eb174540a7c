// `colocate acquire`: a stage's samples taken straight from the devices (a Fastrak on a serial
// line or its byte log), each when the device is held still, recorded through the Recorder (each
// durable before the next is taken), then solved on the server.
#include <poll.h>
#include <unistd.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include "calib/geometry/rotation.hpp"
#include "clients/acquire/stillness.hpp"
#include "clients/cli/acquire_arm.hpp"
#include "clients/cli/acquire_eye_stage.hpp"
#include "clients/cli/acquire_live.hpp"
#include "clients/cli/acquire_session.hpp"
#include "clients/cli/acquire_sources.hpp"
#include "clients/cli/acquire_stages.hpp"
#include "clients/cli/commands.hpp"
#include "clients/cli/service_options.hpp"
#include "clients/devices/fastrak/fastrak_device.hpp"
#include "clients/devices/phantom/joint_stream.hpp"
#include "clients/io/csv_table.hpp"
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
    "       [--auto] [--min-samples N] [--max-samples N] [--still-mm MM] [--still-deg DEG]\n"
    "       [--still-s S] [--json] [--no-live] [--domain N] [--timeout-s T] [--profiles FILE]";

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
    "device-error, solved, end). At a terminal (standard output a tty, not --json) a live status\n"
    "line stays below the event lines (plain ANSI, fine over ssh): how far the last window is\n"
    "from still (mm, degrees; the arm's joints in rad), how long the device has been held, the\n"
    "samples so far, the coverage and the stage's preliminary result; --no-live turns it off.\n"
    "Piped output never has it.\n"
    "The tracker is configured to send `units` and `format` as given (default cm, ascii,\n"
    "station 1, quaternions; orientation=euler for Euler angles) and read in continuous mode;\n"
    "fastrak-log:FILE decodes a byte log recorded with --byte-log instead.\n"
    "Without --auto a sample is taken when asked for (Enter on standard input, or the stylus\n"
    "button of the arm's stream) and only if the last window is still: refused while moving,\n"
    "with the spread measured. Either way it ends when the stage's requirement is met, never\n"
    "before --min-samples and at --max-samples, then solves on the server. Driven by the\n"
    "tracker (--tracker):\n"
    "  pivot         raw tracker readings (corrected by the server with the active tracker\n"
    "                result; --pre-corrected sends them as given). Requirement: the rotations'\n"
    "                spread about their least-turned axis (the solve's own measure) at least\n"
    "                --min-spread-deg (default 15). Samples 12..60 by default.\n"
    "  touch         the receiver's readings with its hotspot held on one fixed point, --point\n"
    "                X,Y,Z (transmitter frame, mm), turned between holds; raw, corrected as for\n"
    "                pivot (--pre-corrected: as given). Requirement: the orientations' spread as\n"
    "                for pivot (--min-spread-deg, default 15). Samples 8..40 by default.\n"
    "  tracker-link  the arm's joint readings (--phantom, the joint-stream protocol of\n"
    "                clients/devices/README.md) with the raw reading of the receiver on its\n"
    "                stylus, taken when both are still (the arm: every joint within\n"
    "                --still-joint-rad over the same --still-s of its own stream). Requirement:\n"
    "                --min-near samples within --near-mm of the transmitter. Samples 100..5000.\n"
    "                Solved as --kind tracker (--solve-options OPTIONS.json for its options).\n"
    "  eye-alignment --eye left|right --user U --head-station N --phantom SOURCE: the user aligns\n"
    "                the probe tip with a screen marker (--markers FILE, columns marker_x_mm,\n"
    "                marker_y_mm; default 3 x 3 over 400 x 300 mm) for one eye; each sample is "
    "the\n"
    "                raw reading of the head receiver (station --head-station, read together with\n"
    "                the --tracker station from one Fastrak), the marker the guidance named and "
    "the\n"
    "                arm's joint readings of the same moment (paired by arrival time within\n"
    "                --pair-tolerance-s). Taken when the head receiver and the arm are both "
    "still;\n"
    "                refused while either moves. Requirement: every marker at --depths-per-marker\n"
    "                depths (default 2: arm poses differing by --min-depth-joint-rad), then the\n"
    "                solve's own eye standard deviation at most --max-eye-stddev-mm (default 3; a\n"
    "                further round of markers while it is above). Samples 3..60 by default. "
    "Solved\n"
    "                as --kind view for the user (and --app).\n"
    "Exit codes as for `colocate solve`: 0 solved and active, 3 stored as a candidate, 1 an\n"
    "error (a device lost before the requirement was met: what was recorded is kept), 2 usage.";

// Enter presses waiting on standard input (each newline is one); at its end, *open = false.
int EnterPresses(bool* open) {
  if (!*open) return 0;
  int presses = 0;
  pollfd p{0, POLLIN, 0};
  while (::poll(&p, 1, 0) > 0 && (p.revents & (POLLIN | POLLHUP))) {
    char buffer[256];
    const ssize_t n = ::read(0, buffer, sizeof buffer);
    if (n <= 0) {
      *open = false;
      break;
    }
    for (ssize_t i = 0; i < n; ++i) presses += buffer[i] == '\n' ? 1 : 0;
  }
  return presses;
}

}  // namespace

int RunAcquireCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithArmAcquireOptions(WithServiceOptions({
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
      {"auto", "",
       "non-interactive: samples on stillness only, ends by itself, solves (without it: a "
       "sample on Enter or the stylus button, when still; refused while moving)"},
      {"min-samples", "N",
       "never end before N samples (default 12 pivot, 8 touch, 100 tracker-link; phantom-grid: "
       "the points, screen: the markers, world: 1)"},
      {"max-samples", "N",
       "end at N samples (default 60 pivot, 40 touch, 5000 tracker-link; phantom-grid: 3 x the "
       "points, screen: the markers, world: 1)"},
      {"still-mm", "MM", "stillness: position bound, mm (default 1)"},
      {"still-deg", "DEG", "stillness: rotation bound, degrees (default 0.5)"},
      {"still-s", "S", "stillness: how long, in seconds of records (default 0.5)"},
      {"still-joint-rad", "RAD",
       "tracker-link and the arm-driven kinds: the arm's stillness bound per joint (default "
       "0.002)"},
      {"rate-hz", "HZ", "records per second of the station (default 120 / enabled stations)"},
      {"min-spread-deg", "DEG",
       "pivot, touch: the rotation spread required, RMS about the least-turned axis (default 15; "
       "the "
       "solve refuses below 10)"},
      {"near-mm", "MM", "tracker-link: near the source means within this of it (default 300)"},
      {"min-near", "N", "tracker-link: near-source samples required (default 10)"},
      {"pre-corrected", "",
       "pivot, touch: send the readings as corrected ones (no upstream tracker)"},
      {"point", "X,Y,Z", "touch: the fixed point touched, transmitter frame, mm"},
      {"depths-per-marker", "N", "eye-alignment: alignments per marker at other depths (2)"},
      {"min-depth-joint-rad", "RAD",
       "eye-alignment: another depth means the arm's joints differ by this (default 0.02)"},
      {"pair-tolerance-s", "S",
       "eye-alignment: the arm's and the head's readings at most this apart (default 0.1)"},
      {"max-eye-stddev-mm", "MM",
       "eye-alignment: another round while the solve's eye stddev exceeds this (default 3; 0: "
       "none)"},
      {"solve-options", "OPTIONS.json", "solver options for the final solve"},
      {"byte-log", "FILE", "keep every byte the tracker sent, for fastrak-log:FILE later"},
      {"device-timeout-s", "S", "a device silent this long is an error (default 3)"},
      {"device", "NAME",
       "the measuring device as the session stores it (default tracker; phantom for "
       "phantom-grid, screen for screen, world and eye-alignment)"},
      {"no-solve", "", "record only: end without solving (solve later with `colocate solve`)"},
      {"json", "", "one JSON event per line"},
      {"no-live", "",
       "no live status line at a terminal (it is never drawn with --json or when piped)"},
  }));
  const Args args(argv, specs);
  if (PrintHelpIfAsked(args, kUsage, std::string(kDescription) + "\n" + ArmAcquireDescription(),
                       specs)) {
    return 0;
  }
  RequireNoPositional(args);
  const storage::MeasurementKind kind = MeasurementKindFrom(args);
  if (IsArmKind(kind)) return RunArmAcquire(args, kind);
  const bool link = kind == storage::MeasurementKind::kTrackerLink;
  const bool touch = kind == storage::MeasurementKind::kTouch;
  const bool eye = kind == storage::MeasurementKind::kEyeAlignment;
  if (kind != storage::MeasurementKind::kPivot && !link && !touch && !eye) {
    throw UsageError(std::string("acquire --kind ") + storage::ToString(kind) +
                     ": not acquired from devices yet (pivot, touch, tracker-link, eye-alignment, "
                     "phantom-grid, screen and world are); record its files with `colocate "
                     "record`");
  }
  if (touch != args.Has("point")) {
    throw UsageError(touch ? "acquire --kind touch needs --point X,Y,Z (the touched point, mm)"
                           : "--point applies to --kind touch only");
  }
  const bool interactive = !args.Has("auto");
  if (!args.Has("tracker")) throw UsageError("acquire needs --tracker");
  if ((link || eye) != args.Has("phantom")) {
    throw UsageError(link  ? "acquire --kind tracker-link needs --phantom SOURCE"
                     : eye ? "acquire --kind eye-alignment needs --phantom SOURCE"
                           : "--phantom applies to --kind tracker-link and eye-alignment only");
  }
  if (!eye && (args.Has("head-station") || args.Has("eye") || args.Has("markers"))) {
    throw UsageError("--head-station, --eye and --markers apply to --kind eye-alignment only");
  }
  if ((link || eye) && args.Has("pre-corrected"))
    throw UsageError("--pre-corrected applies to --kind pivot and touch");
  TrackerSpec tracker = ParseTrackerSpec(args.Required("tracker"));
  EyeStageOptions eye_options;
  // The station whose stillness decides (an eye alignment: the head receiver's).
  const int sampled_station = eye ? EyeOptionsFrom(args, &tracker, &eye_options) : tracker.station;
  // Checked before anything connects: a usage error is exit 2, whatever the server.
  const std::vector<double> point =
      touch ? ParseNumberList(args.Required("point"), 3, "--point") : std::vector<double>{};
  tracker.options.byte_log_path = args.Get("byte-log", "");
  const long min_samples = args.Integer("min-samples", link ? 100 : touch ? 8 : eye ? 3 : 12);
  const long max_samples = args.Integer("max-samples", link ? 5000 : touch ? 40 : 60);
  if (min_samples < 3 || max_samples < min_samples || max_samples > 100000) {
    throw UsageError("--min-samples must be at least 3 and --max-samples at least it, got " +
                     std::to_string(min_samples) + " and " + std::to_string(max_samples));
  }
  acquire::StillnessOptions still;
  still.position_mm = args.Number("still-mm", 1.0);
  still.rotation_rad = calib::DegToRad(args.Number("still-deg", 0.5));
  still.duration_s = args.Number("still-s", 0.5);
  still.automatic = !interactive;
  const auto silence = DeviceSilenceFrom(args);
  std::string solve_options;
  if (args.Has("solve-options")) solve_options = io::ReadWholeFile(args.Required("solve-options"));
  Events events(args.Has("json"));
  LiveStatus live(LiveWanted(args.Has("json"), args.Has("no-live")));
  events.set_live(&live);

  const client::RecordSession session = AcquireSession(args, kind, eye ? "screen" : "tracker");

  const auto timeout = TimeoutFrom(args);
  client::Connection connection(ConnectionOptionsFrom(args, "acquire"));
  client::Recorder recorder(connection, AcquireRecorderOptions(timeout));
  const std::int64_t resumed_from = recorder.MaxDurableSeq(session) + 1;
  std::int64_t next_seq = resumed_from;

  std::unique_ptr<TrackerSource> source;
  std::unique_ptr<devices::phantom::JointStreamSource> arm;
  try {
    if (link || eye)
      arm = std::make_unique<devices::phantom::JointStreamSource>(args.Required("phantom"));
    source = std::make_unique<TrackerSource>(tracker, silence);
  } catch (const std::exception& e) {
    events.Emit("device-error", {{"message", e.what()}}, std::string("device: ") + e.what());
    std::cerr << "colocate acquire: " << e.what() << "\n";
    return 1;
  }
  still.records_per_second = args.Number("rate-hz", 120.0 / source->enabled_stations());
  acquire::StillnessDetector detector(still);
  acquire::JointWindow arm_window(args.Number("still-joint-rad", 0.002), still.duration_s);
  HoldTimer hold(still.position_mm, still.rotation_rad);
  std::uint64_t sampled_records = 0;  // of the sampled station: the hold's clock
  std::unique_ptr<Stage> stage;
  std::string resume_note;
  if (eye) {
    auto eye_stage = std::make_unique<EyeStage>(arm_window, eye_options);
    if (resumed_from > 0) {
      eye_stage->Restore(static_cast<std::size_t>(resumed_from));
      resume_note =
          "; the markers continue at marker " + std::to_string(eye_stage->next_marker() + 1);
    }
    stage = std::move(eye_stage);
  } else if (link) {
    stage = std::make_unique<LinkStage>(arm_window, args.Number("near-mm", 300.0),
                                        args.Integer("min-near", 10));
  } else if (touch) {
    const std::vector<double>& p = point;
    stage =
        std::make_unique<TouchStage>(Eigen::Vector3d(p[0], p[1], p[2]), !args.Has("pre-corrected"),
                                     calib::DegToRad(args.Number("min-spread-deg", 15.0)));
  } else {
    stage = std::make_unique<PivotStage>(!args.Has("pre-corrected"),
                                         calib::DegToRad(args.Number("min-spread-deg", 15.0)));
  }
  events.Emit("start",
              {{"kind", storage::ToString(kind)},
               {"session", session.session},
               {"tracker", tracker.path},
               {"resumed_from_seq", resumed_from},
               {"window_records", still.WindowRecords()},
               {"trigger", interactive ? "enter-or-button" : "stillness"}},
              std::string("acquiring ") + storage::ToString(kind) + " into session '" +
                  session.session + "' from " + tracker.path +
                  (resumed_from > 0 ? " (resuming after " + std::to_string(resumed_from) +
                                          " durable samples" + resume_note + ")"
                                    : "") +
                  (link    ? ": hold the stylus still, then move it to the next place"
                   : touch ? ": hold the hotspot still on the point, then turn the hand"
                   : eye   ? ": hold head and probe still with the tip on the line of sight"
                         : ": hold the stylus still on the divot, then tilt it to the next pose") +
                  (interactive ? "; press Enter (or the stylus button) to take each sample" : ""));
  if (const std::string opening = stage->Opening(); !opening.empty()) {
    events.Emit("guidance", {{"message", opening}}, "  " + opening);
  }

  const auto done = [&] {
    return next_seq >= max_samples || (stage->Met() && next_seq >= min_samples);
  };
  std::string stop_error;
  std::size_t refusals = 0;
  bool stdin_open = true, button_down = false;
  auto last_arm = std::chrono::steady_clock::now();
  std::optional<client::SolveOutcome> trial;  // a solve the stage asked for, when it is the last
  const auto solve = [&] {
    client::SolveClient solver(connection);
    client::SolveSpec spec;
    spec.kind = stage->result_kind();
    spec.sessions = {session.session};
    spec.workbench = session.workbench;
    spec.user = session.user;
    spec.application = session.application;
    spec.options_json = solve_options;
    return solver.Solve(spec, timeout);
  };
  // The live line: how still the last window is, how long held, the samples, the coverage and
  // the stage's preliminary result.
  const auto status = [&] {
    const double dp = detector.window_position_deviation_mm();
    const double dr = detector.window_rotation_deviation_rad();
    const bool is_still = dp <= still.position_mm && dr <= still.rotation_rad;
    std::string text = std::string(is_still ? "[still] " : "[moving] ") + Fixed(dp, 2) + " mm " +
                       Fixed(calib::RadToDeg(dr), 2) + " deg";
    if (arm) text += ", arm " + Fixed(arm_window.deviation_rad(), 4) + " rad";
    text += ", held " + Fixed(hold.held_s(), 1) + "/" + Fixed(still.duration_s, 1) + " s | " +
            std::to_string(next_seq) + " samples | " + stage->Progress();
    if (const std::string p = stage->Preliminary(); !p.empty()) text += " | " + p;
    return text;
  };
  const auto emit_solved = [&](const client::SolveOutcome& outcome) {
    EmitSolved(events, storage::ToString(stage->result_kind()), outcome, next_seq);
  };
  // Acquires until done(); a stage whose requirement ends in the solve's own uncertainty is
  // solved then and acquires on while that asks for more.
  for (;;) {
    try {
      // Records a still sample as the stage makes it; false when the stage refused it.
      const auto take = [&](const acquire::StillSample& sample, bool asked) {
        std::string refused;
        const std::optional<storage::Measurement> data = stage->Make(sample, &refused);
        if (!data) {
          detector.Reject();  // the same hold may still give a sample once the arm is still
          // Said at once when asked for; by itself once per hold, when the other device has
          // stayed unready for half a window (a lag of a record or two is normal).
          if (asked || ++refusals == std::max<std::size_t>(2, still.WindowRecords() / 2)) {
            events.Emit("refused", {{"reason", refused}, {"last_record", sample.last_index}},
                        "  not taken: " + refused);
          }
          return false;
        }
        wire::WireSample w;
        w.seq = next_seq;
        w.recorded_us = sample.last_arrival_us;
        w.data = *data;
        const client::RecordReport report = recorder.Record(session, {w});
        if (!report.complete()) {
          throw std::runtime_error("the server did not acknowledge sample " +
                                   std::to_string(next_seq) + ": " + report.ToString());
        }
        ++next_seq;
        refusals = 0;
        stage->Taken(sample);
        json fields = {{"seq", w.seq},
                       {"count", next_seq},
                       {"first_record", sample.first_index},
                       {"last_record", sample.last_index},
                       {"deviation_mm", sample.max_position_deviation_mm},
                       {"deviation_deg", calib::RadToDeg(sample.max_rotation_deviation_rad)},
                       {"durable", true}};
        fields.update(stage->Coverage());
        events.Emit("sample", fields,
                    "sample " + std::to_string(next_seq) + " durable (held within " +
                        Fixed(sample.max_position_deviation_mm, 2) + " mm over " +
                        std::to_string(sample.records) + " records); " + stage->Progress());
        std::string advice = stage->Advice();
        if (advice.empty()) {
          advice = next_seq < min_samples
                       ? "coverage met; " + std::to_string(min_samples - next_seq) +
                             " more sample(s) before --min-samples"
                       : "requirement met";
        }
        events.Emit("guidance", {{"message", advice}}, "  " + advice);
        return true;
      };
      while (!done() && !source->at_end()) {
        int presses = interactive ? EnterPresses(&stdin_open) : 0;
        if (interactive && !stdin_open && !arm) {
          throw std::runtime_error(
              "standard input is closed and there is no stylus button to press: no sample can be "
              "asked for (give --auto to sample on stillness)");
        }
        if (arm) {
          const auto samples = arm->Read(std::chrono::milliseconds(0));
          for (const auto& s : samples) {
            arm_window.Add(s.t_us, s.psi_rad);
            stage->ArmArrived(s.arrival_us);
            if (interactive && s.button_pressed() && !button_down)
              ++presses;  // a press, not a hold
            button_down = s.button_pressed();
          }
          const auto now = std::chrono::steady_clock::now();
          if (!samples.empty()) {
            last_arm = now;
          } else if (!arm->is_file() && now - last_arm > silence) {
            throw devices::phantom::JointStreamError(
                "PHANToM source '" + args.Required("phantom") + "': no sample for " +
                std::to_string(silence.count()) + " ms (the arm stopped sending)");
          }
        }
        for (const fastrak::FastrakRecord& r :
             source->Next(std::chrono::milliseconds(arm || interactive ? 5 : 200))) {
          if (r.station != sampled_station) continue;
          hold.Add(r.X_transmitter_receiver(),
                   static_cast<double>(sampled_records++) / still.records_per_second);
          const auto sample = detector.Add(r.X_transmitter_receiver(), r.index, r.arrival_us);
          if (!sample) {
            if (!detector.waiting_for_move()) refusals = 0;
            continue;
          }
          take(*sample, false);
          if (done()) break;
        }
        for (; presses > 0 && !done(); --presses) {
          std::string why;
          const auto sample = detector.TakeNow(&why);
          if (!sample) {
            if (eye)
              why = "the head receiver (station " + std::to_string(sampled_station) + "): " + why;
            events.Emit("refused", {{"reason", why}}, "  not taken: " + why);
            continue;
          }
          take(*sample, true);
        }
        live.Set(status());
      }
    } catch (
        const std::runtime_error& e) {  // a device lost (SerialError, JointStreamError), the server
      stop_error = e.what();
    }
    if (!stop_error.empty() || args.Has("no-solve") || !stage->WantsTrialSolve() ||
        next_seq < min_samples || !stage->Met()) {
      break;
    }
    live.Set("solving on the server (" + std::to_string(next_seq) + " samples) ...", true);
    trial = solve();
    emit_solved(*trial);
    std::string more;
    if (!trial->ok() || next_seq >= max_samples || source->at_end() ||
        !stage->NeedsMore(*trial, &more)) {
      break;
    }
    events.Emit("guidance", {{"message", more}}, "  " + more);
    trial.reset();
    source->Resume();  // the devices were not read while the server solved
    last_arm = std::chrono::steady_clock::now();
  }
  live.Stop();
  source.reset();
  arm.reset();
  const bool enough = next_seq >= min_samples && (stage->Met() || next_seq >= max_samples ||
                                                  (stop_error.empty() && tracker.log));
  EmitStopped(events, stop_error, enough, "the log ended before --min-samples were taken", session,
              next_seq);
  if (!enough) return 1;
  const std::string solve_kind = storage::ToString(stage->result_kind());
  if (args.Has("no-solve")) {
    EmitUnsolvedEnd(events, solve_kind, session, next_seq);
    return 0;
  }
  const client::SolveOutcome outcome = trial ? *trial : solve();
  if (!trial) emit_solved(outcome);
  return AcquireExitCode(outcome);
}

}  // namespace colocate::cli
