#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "clients/report/report.hpp"
#include "clients/report/svg_plot.hpp"

// The report's sections, one renderer per stage of the paper, and what they share. Internal to
// clients/report.
namespace colocate::report::detail {

using storage::Json;
using storage::ResultKind;
using storage::ResultRecord;

// A section being written: its anchor and title, HTML body, figures.
class Section {
 public:
  Section(std::string anchor, std::string title);
  const std::string& anchor() const { return anchor_; }
  const std::string& title() const { return title_; }
  const std::string& html() const { return html_; }
  const std::vector<std::string>& figures() const { return figures_; }

  // A figure with its numbers beside it (an HTML table or list).
  void AddFigure(const Plot& plot, const std::string& numbers_html);
  void AddHtml(const std::string& html) { html_ += html; }
  void AddParagraph(const std::string& text);  // escaped

 private:
  std::string anchor_;
  std::string title_;
  std::string html_;
  std::vector<std::string> figures_;
};

// The results a report shows, with the selection applied.
class ResultSet {
 public:
  explicit ResultSet(const ReportInput& input);
  const ReportInput& input() const { return input_; }
  // Results that apply to the selection (all of them when nothing is selected), newest first.
  std::vector<const ResultRecord*> Relevant(ResultKind kind) const;
  // The one a stage section shows for a slot: the selected result, else the active relevant
  // ones (one per slot), newest first.
  std::vector<const ResultRecord*> Shown(ResultKind kind) const;
  const ResultRecord* Find(std::int64_t id) const;
  // Every result of the input of a kind, newest first (the history).
  std::vector<const ResultRecord*> All(ResultKind kind) const;

 private:
  const ReportInput& input_;
};

// "result 12 (view, user alice, left eye)".
std::string Describe(const ResultRecord& r);
// "user alice / left eye", "device phantom-3.0L", ...
std::string SlotText(const ResultRecord& r);
// UTC "2026-12-17 07:15:39".
std::string UtcText(std::int64_t us);
// A number with `decimals` decimals, or "-" when absent or not finite.
std::string Fixed(std::optional<double> value, int decimals = 2);
// A member of a JSON object as a finite number, when it is one.
std::optional<double> NumberAt(const Json& object, const std::string& path);
// A JSON array of numbers as doubles (empty when absent); throws naming `where` when an
// element is not a number.
std::vector<double> Numbers(const Json& object, const std::string& key, const std::string& where);
// The stage's headline figure: what its gate judges (label, value in mm).
std::pair<std::string, std::optional<double>> Headline(const ResultRecord& r);

// A two-column table of (name, value) rows, escaped.
std::string KeyValueTable(const std::vector<std::pair<std::string, std::string>>& rows);
// A table with a header row; cells are escaped.
std::string Table(const std::vector<std::string>& header,
                  const std::vector<std::vector<std::string>>& rows);

// The sections, in document order. Each returns nothing when it has nothing to show, after
// adding the reason to `omitted`.
using SectionList = std::vector<Section>;
void AddChainSection(const ResultSet& set, SectionList& out, std::vector<std::string>& omitted);
void AddProjectorSection(const ResultSet& set, SectionList& out, std::vector<std::string>& omitted);
void AddPhantomSection(const ResultSet& set, SectionList& out, std::vector<std::string>& omitted);
void AddTrackerSection(const ResultSet& set, SectionList& out, std::vector<std::string>& omitted);
void AddScreenWorldSection(const ResultSet& set, SectionList& out,
                           std::vector<std::string>& omitted);
void AddHotspotSection(const ResultSet& set, SectionList& out, std::vector<std::string>& omitted);
void AddEyeSection(const ResultSet& set, SectionList& out, std::vector<std::string>& omitted);
void AddDistortionSection(const ResultSet& set, SectionList& out,
                          std::vector<std::string>& omitted);
void AddHistorySection(const ResultSet& set, SectionList& out, std::vector<std::string>& omitted);

// Colours used throughout (nominal, offsets-only, full; candidate, active, retired).
inline constexpr const char* kNominalColour = "#d62728";
inline constexpr const char* kOffsetsColour = "#ff7f0e";
inline constexpr const char* kFullColour = "#1f77b4";
inline constexpr const char* kActiveColour = "#2ca02c";
inline constexpr const char* kCandidateColour = "#ff7f0e";
inline constexpr const char* kRetiredColour = "#7f7f7f";

}  // namespace colocate::report::detail
