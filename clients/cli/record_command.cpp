// `colocate record`: sends a measurement session to the Colocate server over DDS and waits until
// every sample is acknowledged as durable in the server's database.
#include <iostream>
#include <nlohmann/json.hpp>

#include "clients/cli/commands.hpp"
#include "clients/cli/record_samples.hpp"
#include "clients/cli/service_options.hpp"
#include "clients/lib/recorder.hpp"
#include "clients/lib/status_names.hpp"
#include "idl/cli/args.hpp"
#include "storage/names.hpp"

namespace colocate::cli {
namespace {

const char* kUsage =
    "colocate record --kind phantom-grid|tracker-link|pivot|touch|eye-alignment|world|screen|"
    "projector-grid\n"
    "       (--samples FILE.csv | --simulate [--seed N]) --session NAME [--user U] [--app A]\n"
    "       [--eye left|right] [--device NAME] [--domain N] [--timeout-s T] [--profiles FILE]";

const char* kDescription =
    "Records a measurement session on the Colocate server. Samples are numbered 0, 1, ... in\n"
    "file order and sent in batches; each batch is acknowledged only once its samples are\n"
    "durable in the server's SQLite database, and batches without an acknowledgement are\n"
    "resent (also across a server restart), so nothing is lost and nothing stored twice:\n"
    "recording the same file into the same session again is a resume.\n"
    "Files (columns by header name): phantom-grid SAMPLES.csv, tracker-link LINK.csv,\n"
    "pivot POSES.csv, touch TOUCHES.csv, eye-alignment ALIGN.csv, screen CORNERS.csv, and\n"
    "world WORLD.csv: ox_mm,oy_mm,oz_mm plus axis points xx_mm..yz_mm or directions\n"
    "xdx..ydz, optional left_handed 0|1; projector-grid GRID.csv: mx_mm,my_mm (where a\n"
    "grid intersection appeared on the screen) and ix_mm,iy_mm (where it was meant to be: the\n"
    "sheet's intersection), screen frame, as `colocate screen linearize` reads it; it needs no\n"
    "upstream stage. An optional recorded_us column is honoured.\n"
    "Raw forms, chained by the server through the active upstream results (a file with both\n"
    "raw and Cartesian columns is read raw, and says so):\n"
    "  tracker-link   psi1_rad..psi6_rad with tracker_x_mm..tracker_qz        (PHANToM)\n"
    "  screen         psi1_rad..psi6_rad with corner and/or sx_mm,sy_mm        (PHANToM)\n"
    "  pivot          tracker_x_mm..tracker_qz as the tracker reports it       (tracker)\n"
    "  touch          tracker_* with psi1_rad..psi6_rad or tx_mm..tz_mm       (tracker, PHANToM)\n"
    "  eye-alignment  head_x_mm..head_qz, marker_x_mm,marker_y_mm, psi*_rad   (all three)\n"
    "  world          origin_psi1_rad.., x_psi1_rad.., y_psi1_rad..            (PHANToM, screen)\n"
    "Exit code 0 only when the server acknowledged every sample as durable; 1 otherwise\n"
    "(rejected samples are listed with the server's reason).";

// The device a kind is measured with, as the server registers it by default.
std::string DefaultDevice(storage::MeasurementKind kind) {
  switch (kind) {
    case storage::MeasurementKind::kPhantomGrid:
      return "phantom";
    case storage::MeasurementKind::kTrackerLink:
    case storage::MeasurementKind::kPivot:
    case storage::MeasurementKind::kTouch:
      return "tracker";
    case storage::MeasurementKind::kProjectorGrid:
      return "projector";
    default:
      return "screen";
  }
}

nlohmann::json ReportToJson(const client::RecordReport& r, const std::string& session) {
  nlohmann::json rejected = nlohmann::json::array();
  for (const auto& s : r.rejected) {
    rejected.push_back(
        {{"seq", s.seq}, {"status", client::StatusName(s.status)}, {"message", s.message}});
  }
  return {{"session", session},
          {"samples", r.samples},
          {"durable", r.durable},
          {"stored", r.stored},
          {"duplicates", r.duplicates},
          {"rejected", rejected},
          {"unacknowledged", r.unacknowledged},
          {"max_durable_seq", r.max_durable_seq},
          {"batches_sent", r.batches_sent},
          {"resends", r.resends},
          {"complete", r.complete()},
          {"error", r.error}};
}

}  // namespace

int RunRecordCommand(const std::vector<std::string>& argv) {
  const std::vector<OptionSpec> specs = WithServiceOptions({
      {"kind", "KIND",
       "phantom-grid, tracker-link, pivot, touch, eye-alignment, world, screen, "
       "projector-grid"},
      {"samples", "FILE.csv",
       "the measurements (format of the kind, see above; - for standard input)"},
      {"simulate", "", "take the samples from the simulator instead of a file"},
      {"seed", "N", "simulator seed (default 1)"},
      {"out-model", "MODEL.json",
       "phantom-grid --simulate: write the simulated arm's starting model (for solve --model)"},
      {"session", "NAME", "the session's name (1..64 characters): its identity on the server"},
      {"user", "U", "the user the measurements are of (eye-alignment, touch, ...)"},
      {"app", "A", "the application (world frames, application-specific results)"},
      {"eye", "left|right", "eye-alignment: which eye"},
      {"device", "NAME",
       "the measuring device (default phantom, tracker, screen or projector by kind)"},
      {"width-mm", "MM",
       "screen: the screen's measured width (needed for rows that name a corner; the solve "
       "publishes it)"},
      {"height-mm", "MM", "screen: the screen's measured height"},
      {"batch-size", "N", "samples per batch, 1..1000 (default 500)"},
      {"client", "NAME", "the recording client as the session stores it (default colocate-record)"},
      {"json", "", "print the report as JSON"},
  });
  const Args args(argv, specs);
  if (PrintHelpIfAsked(args, kUsage, kDescription, specs)) return 0;
  RequireNoPositional(args);
  const storage::MeasurementKind kind = MeasurementKindFrom(args);
  if (args.Has("samples") == args.Has("simulate")) {
    throw UsageError("give exactly one of --samples FILE.csv and --simulate");
  }
  if (args.Has("seed") && !args.Has("simulate")) throw UsageError("--seed needs --simulate");
  if (args.Has("out-model") &&
      !(args.Has("simulate") && kind == storage::MeasurementKind::kPhantomGrid)) {
    throw UsageError("--out-model needs --kind phantom-grid --simulate");
  }
  RecordInput input;
  input.simulated_model_path = args.Get("out-model", "");
  if (args.Has("eye")) {
    try {
      input.eye = storage::ParseEye(args.Required("eye"), "--eye");
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  }
  if (kind == storage::MeasurementKind::kEyeAlignment && !input.eye) {
    throw UsageError("--eye left|right is required for --kind eye-alignment");
  }
  if (kind != storage::MeasurementKind::kEyeAlignment && input.eye) {
    throw UsageError("--eye applies to --kind eye-alignment only");
  }
  if (const auto size = OptionalPositivePair(args, "width-mm", "height-mm")) {
    input.screen_width_mm = size->first;
    input.screen_height_mm = size->second;
  }
  const long batch_size = args.Integer("batch-size", 500);
  if (batch_size < 1 || batch_size > 1000) {
    throw UsageError("--batch-size must be 1..1000, got " + std::to_string(batch_size));
  }

  client::RecordSession session;
  session.session = args.Required("session");
  session.kind = kind;
  session.workbench = WorkbenchFrom(args);
  session.device = args.Get("device", DefaultDevice(kind));
  session.user = args.Get("user", "");
  session.application = args.Get("app", "");
  session.client = args.Get("client", "colocate-record");

  const std::vector<wire::WireSample> samples =
      args.Has("simulate") ? SimulateRecordSamples(kind, ParseSeed(args, "seed", 1), input)
                           : ReadRecordSamples(kind, args.Required("samples"), input);

  const auto timeout = TimeoutFrom(args);
  client::Connection connection(ConnectionOptionsFrom(args, "record"));
  client::RecorderOptions options;
  options.batch_size = static_cast<std::size_t>(batch_size);
  options.server_timeout = timeout;
  options.ack_timeout = std::min(timeout, std::chrono::milliseconds(5000));
  client::Recorder recorder(connection, options);
  const client::RecordReport report = recorder.Record(session, samples);
  if (args.Has("json")) {
    std::cout << ReportToJson(report, session.session).dump(2) << "\n";
  } else {
    std::cout << "session '" << session.session << "' (" << storage::ToString(kind) << ") on "
              << session.workbench << ": " << report.ToString();
  }
  if (!report.complete()) {
    std::cerr << "colocate record: not every sample is durable: " << report.durable << " of "
              << report.samples << " acknowledged"
              << (report.error.empty() ? "" : " (" + report.error + ")") << "\n";
    return 1;
  }
  return 0;
}

}  // namespace colocate::cli
