// `colocate acquire --kind phantom-grid|screen|world`: samples from the PHANToM's joint stream
// alone, each taken when the arm is held still (judged on its own stream), recorded through the
// Recorder (durable before the next), then solved on the server.
#include "clients/cli/acquire_arm.hpp"

#include <poll.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "clients/acquire/stillness.hpp"
#include "clients/cli/acquire_arm_stages.hpp"
#include "clients/cli/acquire_live.hpp"
#include "clients/cli/acquire_session.hpp"
#include "clients/cli/acquire_sources.hpp"
#include "clients/cli/acquire_world_journal.hpp"
#include "clients/cli/service_options.hpp"
#include "clients/devices/phantom/joint_stream.hpp"
#include "clients/io/csv_table.hpp"
#include "clients/io/phantom/phantom_files.hpp"
#include "clients/lib/recorder.hpp"
#include "clients/lib/solve_client.hpp"
#include "clients/lib/status_names.hpp"

namespace colocate::cli {
namespace {

using devices::phantom::JointSample;
using nlohmann::json;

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

// One hold, one sample, judged on the arm's own stream: a hold is still when the samples of the
// last duration_s of the stream (JointWindow) are all within joint_rad of their mean on every
// joint. After a sample the detector disarms until a joint leaves the sampled mean by more than
// joint_rad (the user moved on), so a hold gives one sample and an arm that never stops none.
class ArmHolds {
 public:
  ArmHolds(double joint_rad, double duration_s)
      : window_(joint_rad, duration_s), joint_rad_(joint_rad) {}
  // Adds a sample; when `automatic`, returns the mean readings if it completes a still window
  // while armed.
  std::optional<JointReadings> Add(const JointSample& s, bool automatic) {
    window_.Add(s.t_us, s.psi_rad);
    for (std::size_t j = 0; j < 6 && !armed_; ++j) {
      if (std::abs(s.psi_rad[j] - sampled_[j]) > joint_rad_) armed_ = true;
    }
    if (!automatic || !armed_) return std::nullopt;
    const auto mean = window_.StillMean();
    if (mean) Disarm(*mean);
    return mean;
  }
  // A sample asked for (button, Enter): the window's mean if still and this hold has none yet.
  std::optional<JointReadings> TakeNow(std::string* why) {
    const auto mean = window_.StillMean();
    if (!mean) {
      *why = window_.deviation_rad() > joint_rad_
                 ? "moving: the arm's joints spread " + Fixed(window_.deviation_rad(), 4) +
                       " rad over the last window (bound " + Fixed(joint_rad_, 4) + " rad)"
                 : "not enough of the arm's stream yet for a window";
    } else if (!armed_) {
      *why = "this hold is already sampled: move on to the next";
    } else {
      Disarm(*mean);
      return mean;
    }
    return std::nullopt;
  }
  double deviation_rad() const { return window_.deviation_rad(); }

 private:
  void Disarm(const JointReadings& mean) {
    armed_ = false;
    sampled_ = mean;
  }
  acquire::JointWindow window_;
  double joint_rad_;
  bool armed_ = true;
  JointReadings sampled_{};
};

const char* kJournalColumns[] = {"seq",      "point",    "grid",     "qx_mm",
                                 "qy_mm",    "qz_mm",    "psi1_rad", "psi2_rad",
                                 "psi3_rad", "psi4_rad", "psi5_rad", "psi6_rad"};

// The grid stage's journal: one row per durable sample (a GRIDS.csv with seq and point columns,
// readable by `colocate record --kind phantom-grid --samples`).
void AppendJournal(const std::string& path, std::int64_t seq, int point,
                   const storage::PhantomGridSample& m) {
  std::ifstream probe(path);
  const bool fresh = !probe.good() || probe.peek() == std::ifstream::traits_type::eof();
  std::ofstream out(path, std::ios::app);
  if (fresh) {
    for (std::size_t i = 0; i < 12; ++i) out << (i ? "," : "") << kJournalColumns[i];
    out << "\n";
  }
  out.precision(17);
  out << seq << "," << point << "," << m.grid;
  for (const double v : m.q_mm) out << "," << v;
  for (const double v : m.psi_rad) out << "," << v;
  out << "\n";
  if (!out) throw std::runtime_error("--journal " + path + ": cannot write");
}

// Restores a resumed session's durable samples (seq < durable) from the journal; returns how
// many it restored.
std::int64_t RestoreJournal(const std::string& path, std::int64_t durable, GridStage* stage) {
  std::ifstream probe(path);
  if (!probe.good()) return 0;
  const io::CsvTable table = io::CsvTable::ReadFile(path);
  std::int64_t restored = 0;
  for (std::size_t r = 0; r < table.row_count(); ++r) {
    if (table.Integer(r, "seq") != restored || restored >= durable) continue;
    JointReadings psi{};
    for (std::size_t j = 0; j < 6; ++j) {
      psi[j] = table.Number(r, "psi" + std::to_string(j + 1) + "_rad");
    }
    stage->Restore(static_cast<int>(table.Integer(r, "point")), psi);
    ++restored;
  }
  return restored;
}

}  // namespace

int RunArmAcquire(const Args& args, storage::MeasurementKind kind) {
  const std::string kind_name = storage::ToString(kind);
  const bool grid = kind == storage::MeasurementKind::kPhantomGrid;
  const bool screen = kind == storage::MeasurementKind::kScreen;
  if (!args.Has("phantom")) {
    throw UsageError("acquire --kind " + kind_name + " needs --phantom SOURCE (the arm's stream)");
  }
  for (const char* name :
       {"tracker", "point", "pre-corrected", "head-station", "eye", "byte-log", "still-mm",
        "still-deg", "rate-hz", "min-spread-deg", "near-mm", "min-near"}) {
    if (args.Has(name)) {
      throw UsageError(std::string("--") + name + " does not apply to --kind " + kind_name +
                       " (driven by the arm alone)");
    }
  }
  const auto only = [&](bool applies, std::initializer_list<const char*> names) {
    for (const char* name : names) {
      if (!applies && args.Has(name)) {
        throw UsageError(std::string("--") + name + " does not apply to --kind " + kind_name);
      }
    }
  };
  only(grid, {"grid", "grid-id", "model", "mode", "max-condition", "max-tip-stddev-mm",
              "max-tip-std-dev-mm", "grid-placement-mm", "point-tolerance-mm"});
  only(grid || kind == storage::MeasurementKind::kWorld, {"journal"});
  only(screen, {"markers", "width-mm", "height-mm"});
  only(kind == storage::MeasurementKind::kWorld, {"left-handed"});
  if (kind == storage::MeasurementKind::kWorld && args.Get("app", "").empty()) {
    throw UsageError("acquire --kind world needs --app A (a world frame is an application's)");
  }
  // Everything read and checked before anything connects: a usage error is exit 2.
  std::vector<GridPoint> points;
  calib::PhantomModel model;
  std::string model_json;
  GridStageOptions grid_options;
  std::vector<ScreenMarker> markers;
  std::array<double, 2> screen_size{0.0, 0.0};
  if (grid) {
    if (!args.Has("grid")) throw UsageError("acquire --kind phantom-grid needs --grid GRIDS.csv");
    if (!args.Has("model"))
      throw UsageError("acquire --kind phantom-grid needs --model MODEL.json");
    const long grid_id = args.Integer("grid-id", 0);
    if (grid_id < 0) throw UsageError("--grid-id must be 1 or more");
    points = ReadGridPoints(args.Required("grid"), static_cast<int>(grid_id));
    model = io::ReadPhantomModel(args.Required("model"));
    model_json = io::ReadWholeFile(args.Required("model"));
    grid_options.max_condition = args.Number("max-condition", grid_options.max_condition);
    if (args.Has("max-tip-stddev-mm") && args.Has("max-tip-std-dev-mm")) {
      throw UsageError("--max-tip-stddev-mm and --max-tip-std-dev-mm are one option: give one");
    }
    grid_options.max_tip_std_dev_mm =
        args.Number(args.Has("max-tip-std-dev-mm") ? "max-tip-std-dev-mm" : "max-tip-stddev-mm",
                    grid_options.max_tip_std_dev_mm);
    grid_options.grid_placement_mm =
        args.Number("grid-placement-mm", grid_options.grid_placement_mm);
    grid_options.point_tolerance_mm = args.Number("point-tolerance-mm", 25.0);
    if (!(grid_options.max_condition > 1.0)) throw UsageError("--max-condition must exceed 1");
    if (!(grid_options.max_tip_std_dev_mm > 0) || !std::isfinite(grid_options.max_tip_std_dev_mm)) {
      throw UsageError("--max-tip-stddev-mm must be a positive number of mm");
    }
    if (!(grid_options.grid_placement_mm > 0) || !std::isfinite(grid_options.grid_placement_mm)) {
      throw UsageError("--grid-placement-mm must be a positive number of mm");
    }
    if (args.Has("min-samples")) grid_options.min_touched = args.Integer("min-samples", 0);
    const std::string mode = args.Get("mode", "full");
    if (mode != "full" && mode != "offsets") throw UsageError("--mode must be offsets or full");
  }
  if (screen) {
    const double width = args.Number("width-mm", 0.0), height = args.Number("height-mm", 0.0);
    if (args.Has("width-mm") != args.Has("height-mm") || width < 0 || height < 0) {
      throw UsageError("--width-mm and --height-mm go together and must be positive");
    }
    if (!args.Has("markers") && !(width > 0 && height > 0)) {
      throw UsageError(
          "acquire --kind screen needs --markers FILE or --width-mm and --height-mm (the corners)");
    }
    markers = ScreenMarkers(args.Get("markers", ""), width, height);
    screen_size = {width, height};
  }
  const double joint_rad = args.Number("still-joint-rad", 0.002);
  const double still_s = args.Number("still-s", 0.5);
  if (!(joint_rad > 0) || !(still_s > 0)) {
    throw UsageError("--still-joint-rad and --still-s must be positive");
  }
  const bool interactive = !args.Has("auto");
  const auto silence = DeviceSilenceFrom(args);
  std::string solve_options;
  if (args.Has("solve-options")) solve_options = io::ReadWholeFile(args.Required("solve-options"));
  if (grid && !solve_options.empty()) {
    // The stage's gated figures are those of the fit the server's validation will make.
    const nlohmann::json options = nlohmann::json::parse(solve_options, nullptr, false);
    if (options.is_object() && options.contains("validate")) {
      try {
        grid_options.validation =
            calib::ValidationSchemeFromString(options["validate"].get<std::string>());
      } catch (const std::exception& e) {
        throw UsageError("--solve-options: validate: " + std::string(e.what()));
      }
    }
  }
  Events events(args.Has("json"));
  LiveStatus live(LiveWanted(args.Has("json"), args.Has("no-live")));
  events.set_live(&live);
  HoldTimer hold(joint_rad, 0.0);

  // The device the server registers the kind with (as `colocate record`): the arm for its grid
  // calibration, the screen for what is registered to the screen.
  const client::RecordSession session = AcquireSession(args, kind, grid ? "phantom" : "screen");

  const auto timeout = TimeoutFrom(args);
  client::Connection connection(ConnectionOptionsFrom(args, "acquire"));
  client::Recorder recorder(connection, AcquireRecorderOptions(timeout));
  const std::int64_t resumed_from = recorder.MaxDurableSeq(session) + 1;
  std::int64_t next_seq = resumed_from;

  std::unique_ptr<ArmStage> stage;
  GridStage* grid_stage = nullptr;
  WorldStage* world_stage = nullptr;
  std::string world_journal;
  std::string resume_note;
  if (grid) {
    auto g = std::make_unique<GridStage>(points, model, grid_options);
    grid_stage = g.get();
    stage = std::move(g);
    if (resumed_from > 0) {
      const std::int64_t restored =
          args.Has("journal") ? RestoreJournal(args.Required("journal"), resumed_from, grid_stage)
                              : 0;
      if (restored < resumed_from) {
        resume_note = "; " + std::to_string(resumed_from - restored) +
                      " of them are not in a --journal: the guidance does not know their points";
      }
    }
  } else if (screen) {
    stage = std::make_unique<ScreenStage>(markers, screen_size, resumed_from);
  } else {
    // The world's first two holds are journaled as they are taken; a resumed session takes
    // up those of its next sample.
    auto world = std::make_unique<WorldStage>(args.Has("left-handed"), resumed_from);
    world_journal = args.Get("journal", DefaultWorldJournal(session.session));
    for (const auto& psi : RestoreWorldHolds(world_journal, resumed_from)) world->Restore(psi);
    if (world->holds() > 0) {
      resume_note += "; " + std::to_string(world->holds()) + " hold(s) of sample " +
                     std::to_string(resumed_from) + " restored from " + world_journal;
    }
    world_stage = world.get();
    stage = std::move(world);
  }
  const long min_samples = args.Integer("min-samples", stage->default_min_samples());
  const long max_samples =
      args.Integer("max-samples", std::max(min_samples, stage->default_max_samples()));
  if (min_samples < 1 || max_samples < min_samples || max_samples > 100000) {
    throw UsageError("--min-samples must be at least 1 and --max-samples at least it, got " +
                     std::to_string(min_samples) + " and " + std::to_string(max_samples));
  }

  std::unique_ptr<devices::phantom::JointStreamSource> arm;
  try {
    arm = std::make_unique<devices::phantom::JointStreamSource>(args.Required("phantom"));
  } catch (const std::exception& e) {
    events.Emit("device-error", {{"message", e.what()}}, std::string("device: ") + e.what());
    std::cerr << "colocate acquire: " << e.what() << "\n";
    return 1;
  }
  ArmHolds holds(joint_rad, still_s);
  events.Emit("start",
              {{"kind", kind_name},
               {"session", session.session},
               {"phantom", args.Required("phantom")},
               {"resumed_from_seq", resumed_from},
               {"restored_holds", world_stage ? world_stage->holds() : 0},
               {"window_s", still_s},
               {"trigger", interactive ? "enter-or-button" : "stillness"}},
              "acquiring " + kind_name + " into session '" + session.session + "' from " +
                  args.Required("phantom") +
                  (resumed_from > 0 || !resume_note.empty()
                       ? " (resuming after " + std::to_string(resumed_from) + " durable samples" +
                             resume_note + ")"
                       : "") +
                  ": hold the probe still on each point" +
                  (interactive ? "; press Enter (or the stylus button) to take each sample" : ""));
  {
    json fields = stage->Coverage();
    fields["message"] = stage->Next();
    events.Emit("guidance", fields, "  " + stage->Next());
  }

  const auto done = [&] {
    return next_seq >= max_samples || (stage->Met() && next_seq >= min_samples);
  };
  std::string stop_error;
  bool stdin_open = true, button_down = false;
  auto last_arm = std::chrono::steady_clock::now();
  int presses = 0;                  // asked for and not yet answered
  std::optional<JointSample> last;  // the arm's newest sample
  try {
    const auto guide = [&] {
      std::string advice = stage->Advice();
      if (advice.empty()) {
        advice = next_seq < min_samples
                     ? "coverage met; " + std::to_string(min_samples - next_seq) +
                           " more sample(s) before --min-samples"
                     : "requirement met";
      }
      json fields = stage->Coverage();
      fields["message"] = advice;
      events.Emit("guidance", fields, "  " + advice);
    };
    // A still hold: handed to the stage, and recorded when it makes a measurement of it.
    const auto take = [&](const JointReadings& psi, const JointSample& at) {
      acquire::StillSample sample;
      sample.last_index = at.index;
      sample.last_arrival_us = at.arrival_us;
      if (!stage->Hold(psi)) {
        if (world_stage) {  // durable before the guidance moves on
          AppendWorldHold(world_journal, next_seq, static_cast<int>(world_stage->holds()) - 1, psi);
        }
        events.Emit("held", {{"last_record", at.index}, {"psi_rad", psi}, {"t_us", at.t_us}},
                    "  held: " + stage->Progress());
        guide();
        return;
      }
      std::string refused;
      const std::optional<storage::Measurement> data = stage->Make(sample, &refused);
      if (!data) {  // this hold is used up: the user moves to the point asked for
        events.Emit("refused", {{"reason", refused}, {"last_record", at.index}},
                    "  not taken: " + refused);
        return;
      }
      wire::WireSample w;
      w.seq = next_seq;
      w.recorded_us = at.arrival_us;
      w.data = *data;
      const int point = grid_stage ? grid_stage->target() : -1;
      const client::RecordReport report = recorder.Record(session, {w});
      if (!report.complete()) {
        throw std::runtime_error("the server did not acknowledge sample " +
                                 std::to_string(next_seq) + ": " + report.ToString());
      }
      // The world's holds are in the durable sample now: the journal keeps none.
      if (world_stage) std::remove(world_journal.c_str());
      if (grid_stage && args.Has("journal")) {
        AppendJournal(args.Required("journal"), w.seq, point,
                      std::get<storage::PhantomGridSample>(*data));
      }
      ++next_seq;
      stage->Taken(sample);
      json fields = {
          {"seq", w.seq},    {"count", next_seq}, {"last_record", at.index},
          {"t_us", at.t_us}, {"psi_rad", psi},    {"deviation_rad", holds.deviation_rad()},
          {"durable", true}};
      if (point >= 0) fields["point"] = point;
      fields.update(stage->Coverage());
      events.Emit("sample", fields,
                  "sample " + std::to_string(next_seq) + " durable; " + stage->Progress());
      guide();
    };
    while (!done() && !arm->at_end()) {
      presses += interactive ? EnterPresses(&stdin_open) : 0;
      const auto samples = arm->Read(std::chrono::milliseconds(50));
      const auto now = std::chrono::steady_clock::now();
      if (!samples.empty()) {
        last_arm = now;
      } else if (!arm->is_file() && now - last_arm > silence) {
        throw devices::phantom::JointStreamError(
            "PHANToM source '" + args.Required("phantom") + "': no sample for " +
            std::to_string(silence.count()) + " ms (the arm stopped sending)");
      }
      const auto press = [&](const JointSample& s) {
        std::string why;
        if (const auto still = holds.TakeNow(&why)) {
          take(*still, s);
        } else {
          events.Emit("refused", {{"reason", why}, {"last_record", s.index}},
                      "  not taken: " + why);
        }
      };
      for (const JointSample& s : samples) {
        if (done()) break;
        last = s;
        hold.Add(s.psi_rad, static_cast<double>(s.t_us) * 1e-6);
        if (const auto still = holds.Add(s, !interactive)) take(*still, s);
        // A press is taken at its own record (not at the end of the read).
        if (interactive && s.button_pressed() && !button_down) ++presses;
        button_down = s.button_pressed();
        for (; presses > 0 && !done(); --presses) press(s);
      }
      // Enter while no sample came (the arm's stream between lines): the arm as it is now.
      for (; presses > 0 && last && !done(); --presses) press(*last);
      // The live line: the arm's spread over the last window, how long held, the progress.
      live.Set(std::string(holds.deviation_rad() <= joint_rad ? "[still] " : "[moving] ") + "arm " +
               Fixed(holds.deviation_rad(), 4) + " rad, held " + Fixed(hold.held_s(), 1) + "/" +
               Fixed(still_s, 1) + " s | " + std::to_string(next_seq) + " samples | " +
               stage->Progress());
    }
  } catch (const std::runtime_error& e) {  // the arm lost (JointStreamError), the server
    stop_error = e.what();
  }
  live.Stop();
  const bool from_file = arm->is_file();
  arm.reset();
  // A recorded stream read to its end is enough once --min-samples are taken (as a byte log).
  const bool enough = next_seq >= min_samples && (stage->Met() || next_seq >= max_samples ||
                                                  (stop_error.empty() && from_file));
  EmitStopped(events, stop_error, enough, "the stream ended before the requirement was met",
              session, next_seq);
  if (!enough) return 1;
  const std::string solve_kind = storage::ToString(stage->result_kind());
  if (args.Has("no-solve")) {
    EmitUnsolvedEnd(events, solve_kind, session, next_seq);
    return 0;
  }
  client::SolveClient solver(connection);
  client::SolveSpec spec;
  spec.kind = stage->result_kind();
  spec.sessions = {session.session};
  spec.workbench = session.workbench;
  spec.user = session.user;
  spec.application = session.application;
  spec.options_json = solve_options;
  spec.model_json = model_json;
  spec.mode =
      args.Get("mode", "full") == "offsets" ? CALIBRATION_MODE_OFFSETS : CALIBRATION_MODE_FULL;
  const client::SolveOutcome outcome = solver.Solve(spec, timeout);
  EmitSolved(events, solve_kind, outcome, next_seq);
  return AcquireExitCode(outcome);
}

}  // namespace colocate::cli
