// The chain (each stage's result, current or stale, and each stage's own error) and the
// history (every result of a kind over time, with its active periods and who changed it).
#include <algorithm>
#include <map>

#include "clients/report/report_sections.hpp"
#include "storage/names.hpp"

namespace colocate::report::detail {
namespace {

constexpr ResultKind kStages[] = {
    ResultKind::kProjector, ResultKind::kPhantom, ResultKind::kTracker, ResultKind::kScreen,
    ResultKind::kPivot,     ResultKind::kTouch,   ResultKind::kView,    ResultKind::kWorld};

std::string InputsText(const ResultSet& set, const ResultRecord& r) {
  if (r.inputs.empty()) return "(pre-composed input)";
  std::string text;
  for (const auto& [kind, id] : r.inputs) {
    const ResultRecord* input = set.Find(id);
    text += (text.empty() ? "" : ", ") + std::string(storage::ToString(kind)) + " " +
            std::to_string(id);
    if (input && input->status != storage::ResultStatus::kActive) text += " (not active)";
  }
  return text;
}

std::string ShortSlot(const ResultRecord& r) {
  std::string text = storage::ToString(r.slot.kind);
  if (!r.slot.user.empty()) text += " " + r.slot.user;
  if (!r.slot.application.empty()) text += " " + r.slot.application;
  if (r.slot.eye) text += std::string(" ") + storage::ToString(*r.slot.eye);
  if (r.slot.kind == ResultKind::kView && !r.slot.eye) text += " head";
  return text;
}

// A time axis for a span of microseconds: the unit that keeps the numbers readable.
struct TimeAxis {
  std::int64_t origin_us = 0;
  double us_per_unit = 1e6;
  std::string unit = "s";
  double At(std::int64_t us) const { return static_cast<double>(us - origin_us) / us_per_unit; }
};

TimeAxis ChooseTimeAxis(std::int64_t from_us, std::int64_t to_us) {
  TimeAxis axis;
  axis.origin_us = from_us;
  const double span_s = static_cast<double>(to_us - from_us) / 1e6;
  if (span_s > 3 * 86400.0) {
    axis.us_per_unit = 86400e6, axis.unit = "days";
  } else if (span_s > 2 * 3600.0) {
    axis.us_per_unit = 3600e6, axis.unit = "h";
  } else if (span_s > 120.0) {
    axis.us_per_unit = 60e6, axis.unit = "min";
  }
  return axis;
}

// Active periods of each result from the audit log: [from, to) in microseconds.
std::map<std::int64_t, std::vector<std::pair<std::int64_t, std::int64_t>>> ActivePeriods(
    const ResultSet& set, std::int64_t end_us) {
  std::vector<const storage::AuditEntry*> entries;
  for (const auto& e : set.input().audit) entries.push_back(&e);
  std::sort(entries.begin(), entries.end(), [](auto* a, auto* b) {
    return a->at_us != b->at_us ? a->at_us < b->at_us : a->id < b->id;
  });
  std::map<std::int64_t, std::int64_t> open;  // result id -> since
  std::map<std::int64_t, std::vector<std::pair<std::int64_t, std::int64_t>>> periods;
  auto close = [&](std::int64_t id, std::int64_t at) {
    if (auto it = open.find(id); it != open.end()) {
      periods[id].emplace_back(it->second, at);
      open.erase(it);
    }
  };
  for (const auto* e : entries) {
    if (e->action == "activate" || e->action == "rollback") {
      if (e->previous_result_id) close(*e->previous_result_id, e->at_us);
      // An activation retires the slot's other active result even when the audit does not
      // name it: close every open result of the same slot.
      if (const ResultRecord* r = set.Find(e->result_id)) {
        for (auto it = open.begin(); it != open.end();) {
          const ResultRecord* other = set.Find(it->first);
          const auto next = std::next(it);
          if (other && other->id != r->id && other->slot.kind == r->slot.kind &&
              other->slot.scope == r->slot.scope && other->slot.user == r->slot.user &&
              other->slot.application == r->slot.application &&
              other->slot.device == r->slot.device && other->slot.eye == r->slot.eye) {
            close(it->first, e->at_us);
          }
          it = next;
        }
      }
      if (!open.count(e->result_id)) open[e->result_id] = e->at_us;
    } else if (e->action == "retire") {
      close(e->result_id, e->at_us);
    }
  }
  for (const auto& [id, since] : open) periods[id].emplace_back(since, end_us);
  return periods;
}

}  // namespace

void AddChainSection(const ResultSet& set, SectionList& out, std::vector<std::string>& omitted) {
  if (set.input().result_id) {
    omitted.push_back("the chain (a single result was selected)");
    return;
  }
  Section section("chain", "The calibration chain");
  section.AddParagraph(
      "Each stage's result for this selection, in the order of the procedure: the active one "
      "(or, where none is active, the newest candidate), what it was computed from, and "
      "whether every input is still the active result of its stage (a stale result was "
      "computed with a superseded upstream result; `colocate rederive` re-solves it).");
  std::vector<std::vector<std::string>> rows;
  Series figures;
  figures.name = "";
  figures.style = Series::Style::kBars;
  figures.colour = kFullColour;
  Plot plot;
  plot.id = "chain-budget";
  plot.title = "Each stage's own error (held-out where the stage has a held-out figure)";
  plot.y.label = "error (mm)";
  plot.width_px = 720;
  plot.height_px = 440;
  for (ResultKind kind : kStages) {
    for (const ResultRecord* r : set.Shown(kind)) {
      const auto [label, value] = Headline(*r);
      rows.push_back({storage::ToString(kind), SlotText(*r), std::to_string(r->id),
                      storage::ToString(r->status), r->stale ? "stale" : "current",
                      label + " " + Fixed(value), InputsText(set, *r)});
      if (value && r->status == storage::ResultStatus::kActive) {
        figures.x.push_back(static_cast<double>(plot.x.names.size()));
        figures.y.push_back(*value);
        plot.x.names.push_back(ShortSlot(*r));
      }
    }
  }
  if (rows.empty()) {
    omitted.push_back("the chain (no results)");
    return;
  }
  plot.x.label = "stage (active results)";
  plot.series.push_back(figures);
  section.AddHtml(Table(
      {"stage", "slot", "result", "lifecycle", "inputs are", "figure", "computed from"}, rows));
  section.AddFigure(plot,
                    "<p>The figure each stage's acceptance judges, for its active result. "
                    "These are the stages' own errors; the colocation error of the chain "
                    "combines them through the workbench's geometry (the demo measures it "
                    "against the simulator's truth).</p>");
  out.push_back(std::move(section));
}

void AddHistorySection(const ResultSet& set, SectionList& out, std::vector<std::string>& omitted) {
  Section section("history", "History");
  section.AddParagraph(
      "Every result of a stage over time: its figure (points: green active, orange candidate, "
      "grey retired) and its active periods (thick green lines), from the audit log.");
  std::int64_t first_us = 0, last_us = 0;
  bool any = false;
  for (const auto& r : set.input().results) {
    first_us = any ? std::min(first_us, r.created_us) : r.created_us;
    last_us = any ? std::max(last_us, r.created_us) : r.created_us;
    any = true;
  }
  for (const auto& e : set.input().audit) last_us = std::max(last_us, e.at_us);
  if (!any) {
    omitted.push_back("the history (no results)");
    return;
  }
  const std::int64_t end_us = std::max(last_us, set.input().generated_us);
  const TimeAxis axis = ChooseTimeAxis(first_us, end_us);
  const auto periods = ActivePeriods(set, end_us);
  const ResultRecord* selected = set.input().result_id ? set.Find(*set.input().result_id) : nullptr;
  for (ResultKind kind : kStages) {
    // The selected result's slot, else every result of the kind the selection applies to.
    std::vector<const ResultRecord*> results;
    if (selected) {
      for (const ResultRecord* r : set.All(kind)) {
        if (r->slot.kind == selected->slot.kind && SlotText(*r) == SlotText(*selected)) {
          results.push_back(r);
        }
      }
    } else {
      results = set.Relevant(kind);
    }
    if (results.empty()) continue;
    Plot plot;
    plot.id = std::string("history-") + storage::ToString(kind);
    plot.title = std::string(storage::ToString(kind)) + ": results over time";
    plot.x.label = "time since " + UtcText(axis.origin_us) + " UTC (" + axis.unit + ")";
    plot.y.label = Headline(*results.front()).first;
    Series active{"active", Series::Style::kPoints, {}, {}, {}, kActiveColour, 4.0};
    Series candidate{"candidate", Series::Style::kPoints, {}, {}, {}, kCandidateColour, 4.0};
    Series retired{"retired", Series::Style::kPoints, {}, {}, {}, kRetiredColour, 4.0};
    std::vector<std::vector<std::string>> rows;
    for (const ResultRecord* r : results) {
      const std::optional<double> value = Headline(*r).second;
      Series& series = r->status == storage::ResultStatus::kActive      ? active
                       : r->status == storage::ResultStatus::kCandidate ? candidate
                                                                        : retired;
      if (value) {
        series.x.push_back(axis.At(r->created_us));
        series.y.push_back(*value);
        plot.notes.push_back({axis.At(r->created_us), *value, std::to_string(r->id)});
        if (auto it = periods.find(r->id); it != periods.end()) {
          for (const auto& [from, to] : it->second) {
            plot.segments.push_back(
                {axis.At(from), *value, axis.At(to), *value, kActiveColour, 4.0});
          }
        }
      }
      rows.push_back({std::to_string(r->id), UtcText(r->created_us), SlotText(*r),
                      storage::ToString(r->status), Fixed(value), r->requested_by,
                      r->status_reason});
    }
    for (Series* s : {&active, &candidate, &retired}) {
      if (!s->x.empty()) plot.series.push_back(*s);
    }
    if (plot.series.empty()) continue;
    std::vector<std::vector<std::string>> audit_rows;
    std::vector<const storage::AuditEntry*> entries;
    for (const auto& e : set.input().audit) {
      for (const ResultRecord* r : results) {
        if (e.result_id == r->id && e.action != "store") entries.push_back(&e);
      }
    }
    std::sort(entries.begin(), entries.end(), [](auto* a, auto* b) { return a->id > b->id; });
    for (std::size_t i = 0; i < entries.size() && i < 20; ++i) {
      const auto* e = entries[i];
      audit_rows.push_back({UtcText(e->at_us), e->action, std::to_string(e->result_id),
                            e->previous_result_id ? std::to_string(*e->previous_result_id) : "-",
                            e->actor, e->reason});
    }
    section.AddFigure(
        plot,
        Table({"result", "created (UTC)", "slot", "lifecycle", "figure", "requested by", "reason"},
              rows) +
            (audit_rows.empty()
                 ? std::string()
                 : "<p>Changes, newest first:</p>" +
                       Table({"at (UTC)", "action", "result", "replaced", "by", "reason"},
                             audit_rows)));
  }
  if (section.figures().empty()) {
    omitted.push_back("the history (no result has a figure)");
    return;
  }
  out.push_back(std::move(section));
}

}  // namespace colocate::report::detail
