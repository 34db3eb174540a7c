// `colocate report` and `colocate result get` on the demo's database, as a lab engineer runs
// them: from the file, and over DDS from a real colocate-server holding that file; and the
// report opened in a real headless Chromium.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "tests/clients/cli/cli_test_fixture.hpp"
#include "tests/server/core/server_test_support.hpp"

namespace colocate {
namespace {

using nlohmann::json;

std::string Shell(const std::string& command, int* code = nullptr) {
  FILE* pipe = popen((command + " 2>&1 </dev/null").c_str(), "r");
  std::string text;
  char buffer[4096];
  while (pipe != nullptr && std::fgets(buffer, sizeof buffer, pipe) != nullptr) text += buffer;
  const int status = pipe != nullptr ? pclose(pipe) : -1;
  if (code) *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return text;
}

// The number of matches of `pattern` in `text`.
std::size_t Count(const std::string& text, const std::string& pattern) {
  std::size_t n = 0;
  for (std::size_t at = text.find(pattern); at != std::string::npos;
       at = text.find(pattern, at + 1)) {
    ++n;
  }
  return n;
}

// The <svg> element with this id.
std::string Figure(const std::string& html, const std::string& id) {
  const std::size_t start =
      html.find("<svg xmlns='http://www.w3.org/2000/svg' class='figure' id='" + id + "'");
  if (start == std::string::npos) return "";
  return html.substr(start, html.find("</svg>", start) - start);
}

class ReportCliTest : public testing::CliTest {
 protected:
  // One demo for the whole suite: its database is what every test reports on.
  static void SetUpTestSuite() {
    suite_dir_ =
        std::string(::testing::TempDir()) + "colocate_report_suite_" + std::to_string(::getpid());
    std::filesystem::remove_all(suite_dir_);
    std::filesystem::create_directories(suite_dir_);
    const int domain =
        1 + static_cast<int>(std::hash<std::string>{}("report") % 90 + ::getpid() % 100);
    int code = 0;
    demo_output_ =
        Shell("cd '" + suite_dir_ + "' && '" COLOCATE_BINARY "' demo --dir demo --domain " +
                  std::to_string(domain),
              &code);
    demo_ok_ = code == 0;
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(suite_dir_); }
  void SetUp() override {
    CliTest::SetUp();
    ASSERT_TRUE(demo_ok_) << demo_output_;
  }
  static std::string DemoDb() { return suite_dir_ + "/demo/colocate.db"; }

  json ReportJson(const std::string& arguments) const {
    std::string out;
    EXPECT_EQ(Run("report " + arguments + " --json", &out), 0) << arguments << "\n" << out;
    try {
      return json::parse(out);
    } catch (const std::exception& e) {
      ADD_FAILURE() << arguments << ": not JSON: " << e.what() << "\n" << out;
      return json();
    }
  }
  static bool HasFigure(const json& report, const std::string& prefix) {
    for (const auto& id : report["figures"]) {
      if (id.get<std::string>().rfind(prefix, 0) == 0) return true;
    }
    return false;
  }
  static std::string FigureWithPrefix(const json& report, const std::string& prefix) {
    for (const auto& id : report["figures"]) {
      if (id.get<std::string>().rfind(prefix, 0) == 0) return id.get<std::string>();
    }
    return "";
  }

  static std::string suite_dir_;
  static std::string demo_output_;
  static bool demo_ok_;
};
std::string ReportCliTest::suite_dir_;
std::string ReportCliTest::demo_output_;
bool ReportCliTest::demo_ok_ = false;

TEST_F(ReportCliTest, ShowsEveryStageOfTheDemoWithItsNumbers) {
  const json report = ReportJson("--db '" + DemoDb() + "' --out report.html");
  for (const char* prefix :
       {"chain-budget",       "projector-grid-",    "phantom-figure7-",    "phantom-observability-",
        "tracker-residuals-", "tracker-smoothing-", "tracker-distortion-", "tracker-orientation-",
        "tracker-after-",     "tracker-coverage-",  "screen-residuals-",   "pivot-residuals-",
        "touch-residuals-",   "eyes-alice-",        "eyes-bob-",           "eye-lines-",
        "figure5-",           "figure6-",           "history-phantom",     "history-tracker",
        "history-view"}) {
    EXPECT_TRUE(HasFigure(report, prefix)) << prefix << "\n" << report.dump(2);
  }
  EXPECT_TRUE(report["omitted"].empty()) << report.dump(2);
  EXPECT_EQ(report["results"], 16) << report.dump(2);

  const std::string html = Read("report.html");
  // Self-contained: no script, no stylesheet or image from elsewhere.
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_EQ(html.find("href='http"), std::string::npos);
  EXPECT_EQ(html.find("url(http"), std::string::npos);

  // Figure 7: one bar per held-out sample for the nominal table, offsets and full results,
  // and the held-out RMS of the stored result beside it.
  const std::string figure7 = FigureWithPrefix(report, "phantom-figure7-");
  const std::string id = figure7.substr(std::string("phantom-figure7-").size());
  std::string out;
  ASSERT_EQ(Run("result get " + id + " --db '" + DemoDb() + "' --json", &out), 0) << out;
  const json stored = json::parse(out);
  const int held_out = stored["metrics"]["validation"]["held_out_count"].get<int>();
  EXPECT_GT(held_out, 10);
  EXPECT_EQ(Count(Figure(html, figure7), "class='bar'"), 3u * held_out) << figure7;
  char rms[32];
  std::snprintf(rms, sizeof rms, "RMS %.2f",
                stored["metrics"]["validation"]["calibrated"]["rms_mm"].get<double>());
  EXPECT_NE(html.find(rms), std::string::npos) << rms;
  // The tracker's slices draw one cell per node of a table layer.
  const std::string slice = Figure(html, FigureWithPrefix(report, "tracker-distortion-"));
  EXPECT_GT(Count(slice, "class='cell'"), 50u);
  // History: every phantom result is a point (the demo stored two: offsets, then full).
  EXPECT_EQ(Count(Figure(html, "history-phantom"), "class='point'"), 2u);
}

TEST_F(ReportCliTest, NarrowsToAUserOrAResultAndRefusesWhatItDoesNotHave) {
  const json alice = ReportJson("--db '" + DemoDb() + "' --out alice.html --user alice");
  EXPECT_TRUE(HasFigure(alice, "eyes-alice-"));
  EXPECT_FALSE(HasFigure(alice, "eyes-bob-")) << alice.dump(2);
  EXPECT_TRUE(HasFigure(alice, "phantom-figure7-"));  // device results always apply

  const json one = ReportJson("--db '" + DemoDb() + "' --out one.html --result 3");
  EXPECT_EQ(one["sections"], json({"PHANToM kinematic calibration", "History"})) << one.dump(2);

  std::string out;
  EXPECT_EQ(Run("report --db '" + DemoDb() + "' --out x.html --user nobody", &out), 1) << out;
  EXPECT_NE(out.find("--user: no result names 'nobody' (results name: alice, bob)"),
            std::string::npos)
      << out;
  EXPECT_EQ(Run("report --db '" + DemoDb() + "' --out x.html --result 999", &out), 1) << out;
  EXPECT_NE(out.find("no result 999"), std::string::npos) << out;
  EXPECT_FALSE(Exists("x.html"));
  EXPECT_EQ(Run("report --db NOPE.db --out x.html", &out), 1) << out;
  EXPECT_NE(out.find("NOPE.db"), std::string::npos) << out;
  EXPECT_EQ(Run("report --db '" + DemoDb() + "' --out x.html --domain 3", &out), 2) << out;
  EXPECT_EQ(Run("report --db '" + DemoDb() + "'", &out), 2) << out;
  EXPECT_NE(out.find("--out"), std::string::npos) << out;
  EXPECT_EQ(Run("result get --db '" + DemoDb() + "'", &out), 2) << out;
  EXPECT_EQ(Run("result get 0 --db '" + DemoDb() + "'", &out), 2) << out;
  EXPECT_EQ(Run("result get 999 --db '" + DemoDb() + "'", &out), 1) << out;
  EXPECT_NE(out.find("no result 999"), std::string::npos) << out;
}

// The same report and the same stored forms from a running server as from the file.
TEST_F(ReportCliTest, OverDdsGivesWhatTheDatabaseGives) {
  std::filesystem::copy_file(DemoDb(), Path("served.db"));
  const int domain = dds::testing::TestDomainId();
  const std::string partition = dds::testing::TestPartition();
  server::testing::ServerProcess server(Path("served.db"), domain, partition);
  server.Start();
  const std::string dds =
      " --domain " + std::to_string(domain) + " --partition " + partition + " --timeout-s 20";
  const json from_db = ReportJson("--db served.db --out db.html");
  const json over_dds = ReportJson("--out dds.html" + dds);
  EXPECT_EQ(over_dds["figures"], from_db["figures"]);
  EXPECT_EQ(over_dds["results"], from_db["results"]);

  std::string out;
  ASSERT_EQ(Run("result get 3 --out model-dds.json" + dds, &out), 0) << out;
  ASSERT_EQ(Run("result get 3 --out model-db.json --db served.db", &out), 0) << out;
  EXPECT_EQ(Read("model-dds.json"), Read("model-db.json"));
  EXPECT_TRUE(json::parse(Read("model-dds.json")).contains("links"));
  // The whole record with who changed it.
  ASSERT_EQ(Run("result get 3 --json" + dds, &out), 0) << out;
  const json whole = json::parse(out);
  std::set<std::string> actions;
  for (const auto& e : whole["audit"]) actions.insert(e["action"].get<std::string>());
  EXPECT_TRUE(actions.count("activate")) << whole["audit"].dump(2);
  ASSERT_EQ(Run("result get 3 --db served.db --json", &out), 0) << out;
  EXPECT_EQ(json::parse(out)["audit"], whole["audit"]);
  EXPECT_EQ(Run("result get 999" + dds, &out), 1) << out;
  EXPECT_NE(out.find("no result 999"), std::string::npos) << out;
}

// The report in a real browser: no console errors, no resource fetched, every figure drawn
// with non-empty geometry; a screenshot kept as a test artefact.
TEST_F(ReportCliTest, OpensInHeadlessChromiumWithEveryFigureDrawn) {
  const std::string chromium = "/usr/bin/chromium";
  ASSERT_TRUE(std::filesystem::exists(chromium))
      << "chromium is not installed: deploy/install-deps.sh installs Debian's chromium package";
  const json report = ReportJson("--db '" + DemoDb() + "' --out report.html");
  // A copy with a checker that runs on load and writes what the browser drew into the page.
  std::string html = Read("report.html");
  const std::string checker = R"(<script>
window.__errors = [];
window.addEventListener('error', e => __errors.push(String(e.message || e.type)), true);
const originalError = console.error;
console.error = (...a) => { __errors.push(a.join(' ')); originalError(...a); };
window.addEventListener('load', () => {
  const figures = [...document.querySelectorAll('svg.figure')].map(s => {
    const r = s.getBoundingClientRect();
    const d = s.querySelector('g.data');
    const b = d ? d.getBBox() : {width: 0, height: 0};
    return {id: s.id, width: r.width, height: r.height, data_width: b.width,
            data_height: b.height, elements: d ? d.childElementCount : 0};
  });
  const pre = document.createElement('pre');
  pre.id = 'colocate-check';
  pre.textContent = JSON.stringify({errors: __errors, figures: figures,
      resources: performance.getEntriesByType('resource').length});
  document.body.appendChild(pre);
});
</script>)";
  html.insert(html.find("<head>") + 6, checker);
  Write("check.html", html);
  const std::string flags =
      " --headless --no-sandbox --disable-gpu --no-first-run --no-default-browser-check"
      " --disable-extensions --disable-background-networking --disable-component-update"
      " --disable-sync --host-resolver-rules='MAP * ~NOTFOUND' --proxy-server=127.0.0.1:9"
      " --user-data-dir='" +
      Path("profile") + "' --enable-logging=stderr --v=0";
  int code = 0;
  Shell("timeout 180 " + chromium + flags + " --virtual-time-budget=10000 --dump-dom 'file://" +
            Path("check.html") + "' > '" + Path("dom.html") + "' 2> '" + Path("chromium.log") + "'",
        &code);
  ASSERT_EQ(code, 0) << Read("chromium.log");
  const std::string dom = Read("dom.html");
  const std::size_t start = dom.find("<pre id=\"colocate-check\">");
  ASSERT_NE(start, std::string::npos) << "the checker did not run\n" << Read("chromium.log");
  std::string text = dom.substr(start + 25, dom.find("</pre>", start) - start - 25);
  text = std::regex_replace(text, std::regex("&quot;"), "\"");
  text = std::regex_replace(text, std::regex("&lt;"), "<");
  text = std::regex_replace(text, std::regex("&gt;"), ">");
  text = std::regex_replace(text, std::regex("&amp;"), "&");
  const json check = json::parse(text);
  EXPECT_TRUE(check["errors"].empty()) << check["errors"].dump(2);
  EXPECT_EQ(check["resources"], 0) << "the report fetched something";
  EXPECT_EQ(Read("chromium.log").find("Uncaught"), std::string::npos) << Read("chromium.log");
  std::set<std::string> drawn;
  for (const auto& f : check["figures"]) {
    const std::string id = f["id"];
    EXPECT_GT(f["width"].get<double>(), 100) << id;
    EXPECT_GT(f["height"].get<double>(), 100) << id;
    EXPECT_GT(f["data_width"].get<double>(), 1) << id;
    EXPECT_GT(f["data_height"].get<double>(), 1) << id;
    EXPECT_GT(f["elements"].get<int>(), 0) << id;
    drawn.insert(id);
  }
  for (const auto& id : report["figures"]) EXPECT_TRUE(drawn.count(id.get<std::string>())) << id;

  const std::string artefact = std::string(COLOCATE_ARTIFACT_DIR) + "/report.png";
  std::filesystem::create_directories(COLOCATE_ARTIFACT_DIR);
  std::filesystem::remove(artefact);
  Shell("timeout 180 " + chromium + flags + " --window-size=1280,16000 --screenshot='" + artefact +
            "' 'file://" + Path("report.html") + "' 2>> '" + Path("chromium.log") + "'",
        &code);
  ASSERT_EQ(code, 0) << Read("chromium.log");
  ASSERT_TRUE(std::filesystem::exists(artefact)) << Read("chromium.log");
  EXPECT_GT(std::filesystem::file_size(artefact), 50000u);
}

}  // namespace
}  // namespace colocate
