#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "storage/results.hpp"

// The calibration report: one self-contained HTML file (inline SVG and CSS, no scripts, no
// network) that shows a workbench's calibration as pictures with their numbers beside them.
// Rendering is pure: the caller gathers the results (from the database or over DDS) and
// writes the file.
namespace colocate::report {

// What a report is made from and what it shows.
// Invariant: every result carries its estimate, uncertainty and metrics (a stored result
// whole); `audit` holds the audit entries of those results, any order.
struct ReportInput {
  std::string source;     // where the results came from, e.g. "database lab.db"
  std::string workbench;  // empty: any
  std::int64_t generated_us = 0;
  // The selection: a user (with an application) narrows user and application results to
  // theirs (device results always apply); a result id shows that result's stage alone.
  std::optional<std::string> user;
  std::optional<std::string> application;
  std::optional<std::int64_t> result_id;
  std::vector<storage::ResultRecord> results;
  std::vector<storage::AuditEntry> audit;
};

// What was drawn: the ids of the figures (each an <svg class="figure">) and the section
// titles, in document order, and what could not be shown and why.
struct ReportSummary {
  std::vector<std::string> sections;
  std::vector<std::string> figures;
  std::vector<std::string> omitted;  // e.g. "tracker: no tracker result"
};

// The report as an HTML document. Throws std::invalid_argument when `result_id` names no
// result of `input.results`. A section whose stored forms are malformed is left out and listed
// in `omitted` with the result and the field; the other sections are drawn.
std::string RenderHtml(const ReportInput& input, ReportSummary* summary = nullptr);

}  // namespace colocate::report
