// The report document: selection, shared helpers, the page around the sections.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <sstream>
#include <stdexcept>

#include "clients/report/report_sections.hpp"
#include "storage/names.hpp"

namespace colocate::report {
namespace detail {
namespace {

// A slot as one string, for grouping results of one slot.
std::string SlotKey(const ResultRecord& r) {
  const auto& s = r.slot;
  return std::string(storage::ToString(s.kind)) + "|" + storage::ToString(s.scope) + "|" +
         s.workbench + "|" + s.device + "|" + s.user + "|" + s.application + "|" +
         (s.eye ? storage::ToString(*s.eye) : "");
}

bool Applies(const ReportInput& input, const ResultRecord& r) {
  if (!input.workbench.empty() && r.slot.scope == storage::Scope::kDevice &&
      r.slot.workbench != input.workbench) {
    return false;
  }
  const bool user_ok = !input.user || r.slot.user == *input.user;
  const bool app_ok = !input.application || r.slot.application == *input.application;
  switch (r.slot.scope) {
    case storage::Scope::kDevice:
      return true;
    case storage::Scope::kUser:
      return user_ok;
    case storage::Scope::kApplication:
      return app_ok;
    case storage::Scope::kUserApplication:
      return user_ok && app_ok;
  }
  return false;
}

}  // namespace

Section::Section(std::string anchor, std::string title)
    : anchor_(std::move(anchor)), title_(std::move(title)) {}

void Section::AddFigure(const Plot& plot, const std::string& numbers_html) {
  html_ += "<div class='figure-row'><div class='plot'>" + RenderSvg(plot) +
           "</div><div class='numbers'>" + numbers_html + "</div></div>";
  figures_.push_back(plot.id);
}

void Section::AddParagraph(const std::string& text) { html_ += "<p>" + EscapeXml(text) + "</p>"; }

ResultSet::ResultSet(const ReportInput& input) : input_(input) {}

std::vector<const ResultRecord*> ResultSet::All(ResultKind kind) const {
  std::vector<const ResultRecord*> out;
  for (const auto& r : input_.results) {
    if (r.slot.kind == kind) out.push_back(&r);
  }
  std::sort(out.begin(), out.end(), [](auto* a, auto* b) { return a->id > b->id; });
  return out;
}

std::vector<const ResultRecord*> ResultSet::Relevant(ResultKind kind) const {
  std::vector<const ResultRecord*> out;
  for (const ResultRecord* r : All(kind)) {
    if (input_.result_id ? r->id == *input_.result_id : Applies(input_, *r)) out.push_back(r);
  }
  return out;
}

std::vector<const ResultRecord*> ResultSet::Shown(ResultKind kind) const {
  const std::vector<const ResultRecord*> relevant = Relevant(kind);
  if (input_.result_id) return relevant;
  // Per slot: the active result, else the newest (a candidate held back is worth seeing).
  std::map<std::string, const ResultRecord*> by_slot;
  for (const ResultRecord* r : relevant) {
    const ResultRecord*& chosen = by_slot[SlotKey(*r)];
    if (!chosen || (r->status == storage::ResultStatus::kActive &&
                    chosen->status != storage::ResultStatus::kActive)) {
      chosen = r;
    }
  }
  std::vector<const ResultRecord*> out;
  for (const auto& [key, r] : by_slot) out.push_back(r);
  std::sort(out.begin(), out.end(), [](auto* a, auto* b) { return a->id > b->id; });
  return out;
}

const ResultRecord* ResultSet::Find(std::int64_t id) const {
  for (const auto& r : input_.results) {
    if (r.id == id) return &r;
  }
  return nullptr;
}

std::string SlotText(const ResultRecord& r) {
  const auto& s = r.slot;
  std::string text;
  switch (s.scope) {
    case storage::Scope::kDevice:
      text = "device " + s.device;
      break;
    case storage::Scope::kUser:
      text = "user " + s.user;
      break;
    case storage::Scope::kApplication:
      text = "application " + s.application;
      break;
    case storage::Scope::kUserApplication:
      text = "user " + s.user + ", application " + s.application;
      break;
  }
  if (s.eye) text += std::string(", ") + storage::ToString(*s.eye) + " eye";
  if (s.kind == ResultKind::kView && !s.eye) text += ", head frame";
  return text;
}

std::string Describe(const ResultRecord& r) {
  return "result " + std::to_string(r.id) + " (" + storage::ToString(r.slot.kind) + ", " +
         SlotText(r) + ", " + storage::ToString(r.status) + (r.stale ? ", stale" : "") + ")";
}

std::string UtcText(std::int64_t us) {
  const std::time_t seconds = static_cast<std::time_t>(us / 1000000);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%d %H:%M:%S", &tm);
  return buffer;
}

std::string Fixed(std::optional<double> value, int decimals) {
  if (!value || !std::isfinite(*value)) return "-";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, *value);
  return buffer;
}

std::optional<double> NumberAt(const Json& object, const std::string& path) {
  const Json* node = &object;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? dot : dot - start);
    if (!node->is_object() || !node->contains(key)) return std::nullopt;
    node = &(*node)[key];
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  if (!node->is_number()) return std::nullopt;
  const double value = node->get<double>();
  if (!std::isfinite(value)) return std::nullopt;
  return value;
}

std::vector<double> Numbers(const Json& object, const std::string& key, const std::string& where) {
  std::vector<double> out;
  if (!object.is_object() || !object.contains(key)) return out;
  const Json& array = object[key];
  if (!array.is_array()) throw std::invalid_argument(where + "." + key + ": not an array");
  for (std::size_t i = 0; i < array.size(); ++i) {
    if (!array[i].is_number()) {
      throw std::invalid_argument(where + "." + key + "[" + std::to_string(i) + "]: not a number");
    }
    out.push_back(array[i].get<double>());
  }
  return out;
}

std::pair<std::string, std::optional<double>> Headline(const ResultRecord& r) {
  const Json& m = r.metrics;
  switch (r.slot.kind) {
    case ResultKind::kProjector:
      return {"leave-one-out RMS (mm)", NumberAt(m, "leave_one_out_rms_mm")};
    case ResultKind::kPhantom:
      return {"held-out RMS (mm)", NumberAt(m, "validation.calibrated.rms_mm")};
    case ResultKind::kTracker:
      return {"held-out position RMS (mm)", NumberAt(m, "heldout_position_rms_mm")};
    case ResultKind::kScreen:
      return {"touch RMS (mm)", NumberAt(m, "rms_residual_mm")};
    case ResultKind::kPivot:
      return {"pivot RMS (mm)", NumberAt(m, "rms_residual_mm")};
    case ResultKind::kTouch:
      return {"touch RMS (mm)", NumberAt(m, "rms_residual_mm")};
    case ResultKind::kWorld:  // one origin touch has no spread: no figure
      return {"origin RMS (mm)",
              r.sample_count > 1 ? NumberAt(m, "origin_rms_mm") : std::optional<double>()};
    case ResultKind::kView: {
      if (!r.slot.eye) {
        return {"eye separation 1-sigma (mm)", NumberAt(r.estimate, "eye_separation_stddev_mm")};
      }
      const std::vector<double> s =
          Numbers(r.estimate, "eye_offset_stddev_mm", "result " + std::to_string(r.id));
      if (s.size() != 3) return {"eye position 1-sigma (mm)", std::nullopt};
      return {"eye position 1-sigma (mm)", std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2])};
    }
  }
  return {"RMS (mm)", r.rms_mm};
}

std::string KeyValueTable(const std::vector<std::pair<std::string, std::string>>& rows) {
  std::string html = "<table class='kv'>";
  for (const auto& [key, value] : rows) {
    html += "<tr><th>" + EscapeXml(key) + "</th><td>" + EscapeXml(value) + "</td></tr>";
  }
  return html + "</table>";
}

std::string Table(const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows) {
  std::string html = "<table><tr>";
  for (const auto& h : header) html += "<th>" + EscapeXml(h) + "</th>";
  html += "</tr>";
  for (const auto& row : rows) {
    html += "<tr>";
    for (const auto& cell : row) html += "<td>" + EscapeXml(cell) + "</td>";
    html += "</tr>";
  }
  return html + "</table>";
}

}  // namespace detail

namespace {

constexpr const char* kStyle = R"(
body { font-family: sans-serif; margin: 2em; color: #222; max-width: 1200px; }
h1 { margin-bottom: 0.2em; } h2 { border-bottom: 1px solid #ccc; margin-top: 2em; }
.figure-row { display: flex; flex-wrap: wrap; gap: 1.5em; align-items: flex-start;
  margin: 1em 0; break-inside: avoid; page-break-inside: avoid; }
.numbers { font-size: 0.9em; max-width: 460px; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
th, td { border: 1px solid #ddd; padding: 2px 6px; text-align: left; vertical-align: top; }
th { background: #f4f4f4; }
.meta { color: #555; } .omitted { color: #8a6d3b; }
nav ul { columns: 2; }
@media print { body { margin: 0; } nav { display: none; } }
)";

}  // namespace

std::string RenderHtml(const ReportInput& input, ReportSummary* summary) {
  using namespace detail;
  if (input.result_id) {
    bool found = false;
    for (const auto& r : input.results) found = found || r.id == *input.result_id;
    if (!found) {
      throw std::invalid_argument("result_id: no result " + std::to_string(*input.result_id));
    }
  }
  const ResultSet set(input);
  SectionList sections;
  std::vector<std::string> omitted;
  // A stored form one section cannot read leaves that section out, saying why; the rest is drawn.
  using Adder = void (*)(const ResultSet&, SectionList&, std::vector<std::string>&);
  const std::pair<const char*, Adder> adders[] = {{"the chain", AddChainSection},
                                                  {"projector", AddProjectorSection},
                                                  {"PHANToM", AddPhantomSection},
                                                  {"tracker", AddTrackerSection},
                                                  {"screen and world", AddScreenWorldSection},
                                                  {"hotspots", AddHotspotSection},
                                                  {"eyes", AddEyeSection},
                                                  {"visual distortion", AddDistortionSection},
                                                  {"history", AddHistorySection}};
  for (const auto& [name, add] : adders) {
    try {
      add(set, sections, omitted);
    } catch (const std::exception& e) {
      omitted.push_back(std::string(name) + " (" + e.what() + ")");
    }
  }

  std::string selection = "every user and application";
  if (input.result_id) {
    selection = "result " + std::to_string(*input.result_id);
  } else if (input.user || input.application) {
    selection = (input.user ? "user " + *input.user : std::string("every user")) + ", " +
                (input.application ? "application " + *input.application
                                   : std::string("every application"));
  }
  std::ostringstream html;
  html << "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
       << "<title>Colocate calibration report</title><style>" << kStyle << "</style></head><body>"
       << "<h1>Colocate calibration report</h1><p class='meta'>"
       << EscapeXml("Workbench " + (input.workbench.empty() ? "(any)" : input.workbench) + "; " +
                    selection + "; from " + input.source + "; generated " +
                    UtcText(input.generated_us) + " UTC; " + std::to_string(input.results.size()) +
                    " results.")
       << "</p><p class='meta'>Lengths in mm, angles in degrees. Each figure has its numbers "
          "beside it.</p><nav><ul>";
  for (const Section& s : sections) {
    html << "<li><a href='#" << s.anchor() << "'>" << EscapeXml(s.title()) << "</a></li>";
  }
  html << "</ul></nav>";
  if (!omitted.empty()) {
    html << "<p class='omitted'>Not shown: ";
    for (std::size_t i = 0; i < omitted.size(); ++i) {
      html << (i ? "; " : "") << EscapeXml(omitted[i]);
    }
    html << ".</p>";
  }
  for (const Section& s : sections) {
    html << "<section id='" << s.anchor() << "'><h2>" << EscapeXml(s.title()) << "</h2>" << s.html()
         << "</section>";
  }
  html << "</body></html>\n";
  if (summary) {
    *summary = ReportSummary{};
    for (const Section& s : sections) {
      summary->sections.push_back(s.title());
      summary->figures.insert(summary->figures.end(), s.figures().begin(), s.figures().end());
    }
    summary->omitted = omitted;
  }
  return html.str();
}

}  // namespace colocate::report
