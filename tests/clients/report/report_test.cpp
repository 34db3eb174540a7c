// The report's selection and its refusals, on small stored results written out by hand in the
// stored forms (the demo's whole database is reported in tests/e2e/report_cli_test.cpp).
#include "clients/report/report.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace colocate::report {
namespace {

using storage::Json;

storage::ResultRecord Eye(std::int64_t id, const std::string& user, storage::Eye eye) {
  storage::ResultRecord r;
  r.id = id;
  r.slot.kind = storage::ResultKind::kView;
  r.slot.scope = storage::Scope::kUser;
  r.slot.user = user;
  r.slot.eye = eye;
  r.status = storage::ResultStatus::kActive;
  r.created_us = 1'800'000'000'000'000 + id * 1'000'000;
  r.sample_count = 3;
  r.estimate = {{"eye_offset_mm", {-32.0, -41.0, 20.0}},
                {"eye_offset_stddev_mm", {0.4, 0.4, 1.1}},
                {"eye_offset_covariance_mm2", {{0.16, 0, 0}, {0, 0.16, 0}, {0, 0, 1.2}}},
                {"eye_to_line_mm", {0.8, 0.6, 1.3}}};
  return r;
}

storage::ResultRecord Phantom(std::int64_t id) {
  storage::ResultRecord r;
  r.id = id;
  r.slot.kind = storage::ResultKind::kPhantom;
  r.slot.scope = storage::Scope::kDevice;
  r.slot.workbench = "bench-1";
  r.slot.device = "phantom";
  r.status = storage::ResultStatus::kActive;
  r.created_us = 1'800'000'000'000'000;
  r.source_sessions = {"grids"};
  r.metrics = {
      {"mode", "full"},
      {"validation",
       {{"nominal", {{"rms_mm", 40.0}, {"mean_mm", 35.0}, {"max_mm", 70.0}}},
        {"calibrated", {{"rms_mm", 0.8}, {"mean_mm", 0.7}, {"max_mm", 1.5}}},
        {"per_sample",
         {{"index", {2, 5}}, {"nominal_mm", {30.0, 50.0}}, {"calibrated_mm", {0.5, 1.0}}}}}}};
  return r;
}

ReportInput Input() {
  ReportInput input;
  input.source = "test";
  input.generated_us = 1'800'000'100'000'000;
  input.results = {Phantom(1), Eye(2, "alice", storage::Eye::kLeft),
                   Eye(3, "bob", storage::Eye::kLeft)};
  input.audit = {{10, 1'800'000'000'000'000, "admin", "activate", 1, std::nullopt, ""}};
  return input;
}

bool Has(const std::vector<std::string>& figures, const std::string& id) {
  return std::find(figures.begin(), figures.end(), id) != figures.end();
}

TEST(ReportTest, AUserSeesTheirOwnResultsAndTheDevices) {
  ReportInput input = Input();
  input.user = "alice";
  ReportSummary summary;
  const std::string html = RenderHtml(input, &summary);
  EXPECT_TRUE(Has(summary.figures, "eyes-alice-2"));
  EXPECT_FALSE(Has(summary.figures, "eyes-bob-3"));
  EXPECT_TRUE(Has(summary.figures, "phantom-figure7-1"));
  EXPECT_NE(html.find("user alice, every application"), std::string::npos);
}

TEST(ReportTest, Figure7HasABarPerHeldOutSampleAndModel) {
  ReportSummary summary;
  const std::string html = RenderHtml(Input(), &summary);
  const std::size_t start = html.find("id='phantom-figure7-1'");
  ASSERT_NE(start, std::string::npos);
  const std::string svg = html.substr(start, html.find("</svg>", start) - start);
  std::size_t bars = 0;
  for (auto at = svg.find("class='bar'"); at != std::string::npos;
       at = svg.find("class='bar'", at + 1)) {
    ++bars;
  }
  EXPECT_EQ(bars, 4u);  // two held-out samples x (nominal, full)
  EXPECT_NE(html.find("RMS 0.80, mean 0.70, max 1.50"), std::string::npos);
}

TEST(ReportTest, SaysWhatItCouldNotShow) {
  ReportSummary summary;
  RenderHtml(Input(), &summary);
  const auto& omitted = summary.omitted;
  EXPECT_TRUE(std::find(omitted.begin(), omitted.end(), "tracker (no tracker result)") !=
              omitted.end());
  EXPECT_TRUE(std::find(omitted.begin(), omitted.end(),
                        "visual distortion (no head frame with an eye separation)") !=
              omitted.end());
}

TEST(ReportTest, EscapesNamesItPrints) {
  ReportInput input = Input();
  input.results.push_back(Eye(4, "<b>eve</b>", storage::Eye::kRight));
  const std::string html = RenderHtml(input);
  EXPECT_EQ(html.find("<b>eve"), std::string::npos);
  EXPECT_NE(html.find("&lt;b&gt;eve&lt;/b&gt;"), std::string::npos);
}

TEST(ReportTest, RefusesAnUnknownResultAndLeavesOutAMalformedFormByName) {
  ReportInput input = Input();
  input.result_id = 99;
  try {
    RenderHtml(input);
    FAIL() << "rendered a report of a result it does not have";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "result_id: no result 99");
  }
  // A malformed stored form leaves its section out, naming result and field; the rest is drawn.
  ReportInput bad = Input();
  bad.results[0].metrics["validation"]["per_sample"]["nominal_mm"] = {"thirty", 50.0};
  ReportSummary summary;
  RenderHtml(bad, &summary);
  EXPECT_TRUE(std::find(summary.omitted.begin(), summary.omitted.end(),
                        "PHANToM (result 1 metrics.validation.per_sample.nominal_mm[0]: not a "
                        "number)") != summary.omitted.end())
      << ::testing::PrintToString(summary.omitted);
  EXPECT_TRUE(Has(summary.figures, "eyes-alice-2")) << "the other sections were not drawn";
}

}  // namespace
}  // namespace colocate::report
