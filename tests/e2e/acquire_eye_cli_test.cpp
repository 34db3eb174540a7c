// `colocate acquire --kind eye-alignment` end to end: the simulated Fastrak on a pseudo-terminal
// streaming two stations (the head receiver and the stylus receiver), the simulated arm over
// loopback TCP in step with it, a real server with the upstream stages (PHANToM, screen,
// tracker, pivot) recorded and solved first from raw files as a workbench does.
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <regex>
#include <sstream>
#include <thread>

#include "clients/io/csv_table.hpp"
#include "clients/sim/tracker/raw_link_sim.hpp"
#include "clients/sim/workbench/eye_holds_sim.hpp"
#include "clients/sim/workbench/raw_stage_sim.hpp"
#include "tests/e2e/service_cli_fixture.hpp"

namespace colocate {
namespace {

using nlohmann::json;
using sim::EyeHold;
using sim::kEyePeriod;

// The --json events of one name from acquire's output.
std::vector<nlohmann::json> EventsNamed(const std::string& out, const std::string& name) {
  std::vector<nlohmann::json> events;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] != '{') continue;
    const nlohmann::json e = nlohmann::json::parse(line);
    if (e.value("event", "") == name) events.push_back(e);
  }
  return events;
}

std::vector<double> PoseCells(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return {
      X.translation().x(), X.translation().y(), X.translation().z(), q.w(), q.x(), q.y(), q.z()};
}

std::vector<std::string> WithJoints(std::vector<std::string> header) {
  for (const char* j : {"psi1_rad", "psi2_rad", "psi3_rad", "psi4_rad", "psi5_rad", "psi6_rad"})
    header.push_back(j);
  return header;
}

// The markers in the order the test's markers file lists them (columns first, unlike the
// default set).
std::vector<Eigen::Vector2d> Markers() {
  std::vector<Eigen::Vector2d> out;
  for (int ix = 0; ix < 3; ++ix) {
    for (int iy = 0; iy < 3; ++iy) out.emplace_back(-200.0 + 200.0 * ix, -150.0 + 150.0 * iy);
  }
  return out;
}

class AcquireEyeCliTest : public ServiceCliTest {
 protected:
  void SetUp() override {
    ServiceCliTest::SetUp();
    phantom_options_.seed = 1;
    phantom_ = std::make_unique<sim::PhantomSimulator>(phantom_options_);
    link_options_.distortion.far_position_mm = 5.0;
    link_options_.distortion.far_orientation_rad = calib::DegToRad(0.5);
    link_options_.samples = 4000;
    truth_.distortion = link_options_.distortion;
    truth_.X_phantom_screen = sim::BenchScreenPose(phantom_options_);
    io::CsvWriter markers({"marker_x_mm", "marker_y_mm"});
    for (const auto& m : Markers()) markers.AddRow({m.x(), m.y()});
    markers.WriteFile(Path("MARKERS.csv"));
  }

  // The stages upstream of the eyes, recorded from raw files and solved (as
  // tests/e2e/chain_cli_test.cpp does).
  void SolveUpstream() {
    const sim::RawLinkSimulation link =
        sim::SimulateRawLink(*phantom_, phantom_options_, link_options_);
    truth_.X_phantom_transmitter = link.truth.X_phantom_transmitter;
    Record("--kind phantom-grid --simulate --seed 1 --session grids --out-model " +
           Path("MODEL.json"));
    ASSERT_EQ(
        ClientJson("solve --kind phantom --session grids --mode full --model " + Path("MODEL.json"))
            .value("status", ""),
        "ok");
    io::CsvWriter screen(WithJoints({"sx_mm", "sy_mm"}));
    for (const auto& t : sim::SimulateRawScreen(*phantom_, truth_)) {
      std::vector<double> row = {t.p_screen_mm.x(), t.p_screen_mm.y()};
      row.insert(row.end(), t.psi_rad.begin(), t.psi_rad.end());
      screen.AddRow(row);
    }
    screen.WriteFile(Path("SCREEN.csv"));
    Record("--kind screen --samples " + Path("SCREEN.csv") + " --session screen");
    ASSERT_EQ(ClientJson("solve --kind screen --session screen").value("status", ""), "ok");
    std::vector<std::string> header = WithJoints({});
    for (const char* s : {"x_mm", "y_mm", "z_mm", "qw", "qx", "qy", "qz"})
      header.push_back(std::string("tracker_") + s);
    io::CsvWriter csv(header);
    for (const auto& s : link.samples) {
      std::vector<double> row(s.psi_rad.begin(), s.psi_rad.end());
      for (const double v : PoseCells(s.X_transmitter_receiver_measured)) row.push_back(v);
      csv.AddRow(row);
    }
    csv.WriteFile(Path("LINK.csv"));
    Record("--kind tracker-link --samples " + Path("LINK.csv") + " --session link");
    Write("TRACKER-OPTIONS.json", R"({"spacing_mm": 75})");
    ASSERT_EQ(
        ClientJson("solve --kind tracker --session link --options " + Path("TRACKER-OPTIONS.json"))
            .value("status", ""),
        "ok");
    sim::RawPivotSimOptions pivot_options;
    pivot_options.p_phantom_pivot_mm =
        truth_.X_phantom_transmitter *
        (truth_.distortion.metal_center_mm - Eigen::Vector3d(0.0, 0.0, 215.0));
    io::CsvWriter pivot({"tracker_x_mm", "tracker_y_mm", "tracker_z_mm", "tracker_qw", "tracker_qx",
                         "tracker_qy", "tracker_qz"});
    for (const auto& X :
         sim::SimulateRawPivot(truth_, pivot_options).X_transmitter_receiver_measured)
      pivot.AddRow(PoseCells(X));
    pivot.WriteFile(Path("PIVOT.csv"));
    Record("--kind pivot --samples " + Path("PIVOT.csv") + " --session stylus");
    ASSERT_EQ(ClientJson("solve --kind pivot --session stylus").value("status", ""), "ok");
  }

  // The simulated alignments of one eye on the markers in order, as holds.
  std::vector<EyeHold> Holds(const Eigen::Vector3d& p_head_eye, std::uint32_t seed, int count) {
    sim::RawViewSimOptions view;
    view.seed = seed;
    view.alignments = count;
    view.p_head_eye_mm = p_head_eye;
    view.marker_sequence = Markers();
    const Eigen::Isometry3d X_transmitter_screen =
        truth_.X_phantom_transmitter.inverse() * truth_.X_phantom_screen;
    std::vector<EyeHold> holds;
    int i = 0;
    for (const auto& a : sim::SimulateRawView(*phantom_, truth_, view)) {
      holds.push_back({X_transmitter_screen * a.X_screen_head_true, a.psi_rad, false, false, i++});
    }
    return holds;
  }

  std::string Acquire(const std::string& eye, sim::SimulatedFastrak& fake, int arm_port,
                      const std::string& more) {
    return "acquire --kind eye-alignment --eye " + eye + " --user alice --session alice-" + eye +
           " --json --still-s 0.2 --markers " + Path("MARKERS.csv") +
           " --tracker fastrak:" + fake.device_path() +
           ",station=1 --head-station 2 --phantom tcp:127.0.0.1:" + std::to_string(arm_port) + " " +
           more;
  }

  sim::PhantomSimulatorOptions phantom_options_;
  std::unique_ptr<sim::PhantomSimulator> phantom_;
  sim::RawLinkSimOptions link_options_;
  sim::RawWorkbenchTruth truth_;
};

// Each eye: 27 alignments (three rounds of the nine markers) with two holds spoiled, a head
// drifting while the arm is still and an arm moving while the head is still: neither gives a
// sample, every sample is its own hold's alignment on the marker the guidance named, the view
// solve is active, and each eye lies within its reported uncertainty of the truth.
TEST_F(AcquireEyeCliTest, BothEyesAcquiredSolvedActiveAndWithinTheirUncertainty) {
  SolveUpstream();
  if (HasFatalFailure()) return;
  const Eigen::Vector3d truth[2] = {{-31.6, -42.0, 24.0}, {32.3, -41.2, 23.1}};
  for (int k = 0; k < 2; ++k) {
    const std::string eye = k == 0 ? "left" : "right";
    std::vector<EyeHold> holds = Holds(truth[k], 3 + k, 27);
    EyeHold drift = holds[4], moving = holds[9];
    drift.head_drifts = true;
    drift.alignment = -1;
    moving.arm_moves = true;
    moving.alignment = -1;
    holds.insert(holds.begin() + 9, moving);
    holds.insert(holds.begin() + 4, drift);
    sim::SimulatedFastrakOptions fastrak_options;
    fastrak_options.seed = 11 + k;
    fastrak_options.distortion = link_options_.distortion;
    fastrak_options.paced_by_reader = true;
    // A broken acquisition ends (the cable pulled after two passes) instead of hanging.
    fastrak_options.disconnect_after_frames = 2 * holds.size() * kEyePeriod;
    std::unique_ptr<sim::DrivenArmStream> arm;
    fastrak_options.on_frame = [&arm](std::uint64_t f) { arm->Send(f); };
    sim::ArmStreamOptions arm_options;
    arm_options.period_us = 16667;  // one sample per frame of two stations (60 Hz)
    arm = std::make_unique<sim::DrivenArmStream>(sim::EyeHoldArm(holds), arm_options);
    const Eigen::Isometry3d X_stylus(Eigen::Translation3d(250.0, 0.0, 100.0));
    sim::SimulatedFastrak fake(sim::EyeHoldTruth(holds, 2, X_stylus), fastrak_options);
    std::string out;
    // The right eye asks for less uncertainty than the first round gives: the solve's own
    // figure sends it round the markers once more, and it ends at --max-samples.
    const int code = Client(Acquire(eye, fake, arm->port(),
                                    std::string("--auto --max-samples 27") +
                                        (k == 1 ? " --max-eye-stddev-mm 1.0" : "")),
                            &out);
    const auto samples = EventsNamed(out, "sample");
    const auto refusals = EventsNamed(out, "refused");
    const auto guidance = EventsNamed(out, "guidance");
    const auto solved = EventsNamed(out, "solved");
    ASSERT_FALSE(solved.empty()) << out;
    const json& last = solved.back();
    std::printf("%s eye: exit %d, %zu samples, %zu refusals, %zu solve(s), lifecycle %s\n",
                eye.c_str(), code, samples.size(), refusals.size(), solved.size(),
                last.value("lifecycle", "").c_str());
    ASSERT_EQ(code, 0) << out;
    if (k == 0) {
      EXPECT_EQ(solved.size(), 1u) << out;
      EXPECT_EQ(samples.size(), 18u) << "nine markers at two depths";
    } else {
      ASSERT_EQ(solved.size(), 2u) << out;
      const double first = solved[0]["metrics"].value("right_eye_stddev_mm", 0.0);
      EXPECT_GT(first, 1.0) << solved[0].dump();
      EXPECT_EQ(solved[0].value("samples", 0), 18);
      EXPECT_EQ(samples.size(), 27u);
      bool round = false;
      for (const auto& g : guidance)
        round |= g.value("message", "").find("another round") != std::string::npos;
      EXPECT_TRUE(round) << out;
    }
    EXPECT_EQ(last.value("lifecycle", ""), "active") << last.dump();
    // The first guidance names marker 1 of the file; each sample is the alignment of its hold,
    // on the marker named before it.
    ASSERT_FALSE(guidance.empty());
    EXPECT_NE(guidance[0].value("message", "").find("marker 1 at (-200.0, -150.0) mm"),
              std::string::npos)
        << guidance[0].dump();
    ASSERT_GE(samples.size(), 18u) << out;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const std::uint64_t frame = samples[i].value("last_record", std::uint64_t{0}) / 2;
      const EyeHold& hold = holds[(frame / kEyePeriod) % holds.size()];
      EXPECT_EQ(hold.alignment, static_cast<int>(i)) << "sample " << i << " from frame " << frame;
      EXPECT_EQ(samples[i].value("marker", 0u), i % 9 + 1) << samples[i].dump();
    }
    // The arm moving while the head was still was said; the drifting head gave no sample.
    bool arm_refused = false;
    for (const auto& r : refusals)
      arm_refused |= r.value("reason", "").find("arm was moving") != std::string::npos;
    EXPECT_TRUE(arm_refused) << out;

    // The eye's result, as the user's published profile names it (the solve's reply names the
    // last result stored: the head frame once both eyes are known).
    std::int64_t eye_result = 0;
    for (int tries = 0; tries < 50 && eye_result == 0; ++tries) {
      std::string profile_out;
      if (Client("profile get --user alice --json", &profile_out) == 0) {
        const json p = json::parse(profile_out);
        if (p[eye + "_eye"].is_object()) eye_result = p[eye + "_eye"].value("result_id", 0);
      }
      if (eye_result == 0) std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    ASSERT_NE(eye_result, 0) << "no " << eye << " eye in alice's profile";
    const json result = ClientJson("result get " + std::to_string(eye_result));
    const json& estimate = result["estimate"];
    ASSERT_TRUE(estimate["eye_offset_mm"].is_array()) << result.dump(2);
    const Eigen::Vector3d p(estimate["eye_offset_mm"][0], estimate["eye_offset_mm"][1],
                            estimate["eye_offset_mm"][2]);
    Eigen::Matrix3d C;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) C(r, c) = estimate["eye_offset_covariance_mm2"][r][c];
    }
    const Eigen::Vector3d e = p - truth[k];
    const double d2 = e.dot(C.ldlt().solve(e));
    std::printf(
        "%s eye: %.2f mm from the truth, stddev (%.2f, %.2f, %.2f) mm, Mahalanobis^2 %.2f\n",
        eye.c_str(), e.norm(), std::sqrt(C(0, 0)), std::sqrt(C(1, 1)), std::sqrt(C(2, 2)), d2);
    // Within its reported uncertainty: chi-square with 3 degrees of freedom, p = 0.999.
    EXPECT_LT(d2, 16.27) << "eye " << p.transpose() << " vs truth " << truth[k].transpose()
                         << "\ncovariance\n"
                         << C;
  }
  // Both eyes known: the user's profile carries them and the head frame.
  const json profile = ClientJson("profile get --user alice");
  std::printf("profile: %s\n", profile.dump().substr(0, 600).c_str());
  EXPECT_NE(profile.dump().find("eye_separation"), std::string::npos) << profile.dump(2);
}

// Without --auto, the stylus button at frame 30 of each hold: a head drifting during the hold is
// refused naming the head receiver, an arm moving while the head is still naming the arm; the
// still holds give their samples.
TEST_F(AcquireEyeCliTest, AHeadMovingDuringTheHoldIsRefused) {
  truth_.X_phantom_transmitter = sim::SimulateRawLink(*phantom_, phantom_options_,
                                                      [] {
                                                        sim::RawLinkSimOptions o;
                                                        o.samples = 10;
                                                        return o;
                                                      }())
                                     .truth.X_phantom_transmitter;
  std::vector<EyeHold> holds = Holds(Eigen::Vector3d(-31.6, -42.0, 24.0), 5, 3);
  EyeHold drift = holds[1], moving = holds[1];
  drift.head_drifts = true;
  moving.arm_moves = true;
  drift.alignment = moving.alignment = -1;
  holds.insert(holds.begin() + 1, {drift, moving});
  sim::SimulatedFastrakOptions fastrak_options;
  fastrak_options.paced_by_reader = true;
  fastrak_options.disconnect_after_frames = 2 * holds.size() * kEyePeriod;
  std::unique_ptr<sim::DrivenArmStream> arm;
  fastrak_options.on_frame = [&arm](std::uint64_t f) { arm->Send(f); };
  sim::ArmStreamOptions arm_options;
  arm_options.period_us = 16667;
  arm = std::make_unique<sim::DrivenArmStream>(sim::EyeHoldArm(holds, 30), arm_options);
  sim::SimulatedFastrak fake(
      sim::EyeHoldTruth(holds, 3, Eigen::Isometry3d(Eigen::Translation3d(250, 0, 100))),
      fastrak_options);
  std::string out;
  ASSERT_EQ(Client("acquire --kind eye-alignment --eye left --user bob --session bob-left --json "
                   "--still-s 0.2 --min-samples 3 --max-samples 3 --no-solve --tracker fastrak:" +
                       fake.device_path() +
                       " --head-station 3 --phantom tcp:127.0.0.1:" + std::to_string(arm->port()),
                   &out),
            0)
      << out;
  const auto samples = EventsNamed(out, "sample");
  const auto refusals = EventsNamed(out, "refused");
  ASSERT_EQ(samples.size(), 3u) << out;
  const int want[] = {0, 3, 4};
  for (std::size_t i = 0; i < 3; ++i) {
    const std::uint64_t frame = samples[i].value("last_record", std::uint64_t{0}) / 2;
    EXPECT_EQ(frame / kEyePeriod, static_cast<std::uint64_t>(want[i])) << samples[i].dump();
  }
  ASSERT_GE(refusals.size(), 2u) << out;
  const std::string head = refusals[0].value("reason", ""),
                    arm_reason = refusals[1].value("reason", "");
  EXPECT_NE(head.find("head receiver (station 3): moving"), std::string::npos) << head;
  EXPECT_NE(arm_reason.find("arm was moving"), std::string::npos) << arm_reason;
}

// The arm's stream lagging the head beyond --pair-tolerance-s (the arm paired with the head by
// arrival time): in holds 1 and 2 the arm, already still on the hold's pose, stops sending
// while the head holds still (its lines come later, in one burst, when the head moves on), and
// the head's frames come 20 ms apart, so when the head's window is still the arm's newest
// reading is at least 9 frames (180 ms) old. Those holds give no sample and are refused naming
// the lag in ms and the option; holds 0, 3 and 4, in step, give the three samples.
TEST_F(AcquireEyeCliTest, AnArmLaggingTheHeadBeyondThePairingToleranceIsRefusedNamingTheLag) {
  truth_.X_phantom_transmitter = sim::SimulateRawLink(*phantom_, phantom_options_,
                                                      [] {
                                                        sim::RawLinkSimOptions o;
                                                        o.samples = 10;
                                                        return o;
                                                      }())
                                     .truth.X_phantom_transmitter;
  std::vector<EyeHold> holds = Holds(Eigen::Vector3d(-31.6, -42.0, 24.0), 5, 5);
  const auto lagging = [](std::uint64_t hold) { return hold % 5 == 1 || hold % 5 == 2; };
  holds[1].alignment = holds[2].alignment = -1;
  // The arm reaches a lagging hold's pose during the move before it (still by the hold's start).
  const sim::ArmTrajectory in_step = sim::EyeHoldArm(holds);
  const sim::ArmTrajectory arm_path = [&, in_step](std::uint64_t k) {
    const std::uint64_t h = k / kEyePeriod, in = k % kEyePeriod;
    sim::ArmSample a = in_step(k);
    if (in >= sim::kEyeHoldFrames && lagging(h + 1)) a.psi_rad = holds[(h + 1) % 5].psi_rad;
    return a;
  };
  sim::SimulatedFastrakOptions fastrak_options;
  fastrak_options.paced_by_reader = true;
  fastrak_options.disconnect_after_frames = 2 * holds.size() * kEyePeriod;
  std::unique_ptr<sim::DrivenArmStream> arm;
  std::uint64_t unsent = 0;  // the arm's first sample not yet sent
  fastrak_options.on_frame = [&](std::uint64_t f) {
    const std::uint64_t h = f / kEyePeriod, in = f % kEyePeriod;
    if (lagging(h) && in < sim::kEyeHoldFrames) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the arm silent meanwhile
      return;
    }
    for (; unsent <= f; ++unsent) arm->Send(unsent);  // in step again: the late lines at once
  };
  sim::ArmStreamOptions arm_options;
  arm_options.period_us = 16667;
  arm = std::make_unique<sim::DrivenArmStream>(arm_path, arm_options);
  sim::SimulatedFastrak fake(
      sim::EyeHoldTruth(holds, 2, Eigen::Isometry3d(Eigen::Translation3d(250, 0, 100))),
      fastrak_options);
  std::string out;
  ASSERT_EQ(Client("acquire --kind eye-alignment --eye left --user carol --session carol-left "
                   "--json --auto --still-s 0.15 --min-samples 3 --max-samples 3 --no-solve "
                   "--tracker fastrak:" +
                       fake.device_path() +
                       " --head-station 2 --phantom tcp:127.0.0.1:" + std::to_string(arm->port()),
                   &out),
            0)
      << out;
  const auto samples = EventsNamed(out, "sample");
  ASSERT_EQ(samples.size(), 3u) << out;
  const std::uint64_t want[] = {0, 3, 4};
  for (std::size_t i = 0; i < 3; ++i) {
    const std::uint64_t frame = samples[i].value("last_record", std::uint64_t{0}) / 2;
    EXPECT_EQ(frame / kEyePeriod, want[i]) << "no sample while the arm lagged\n"
                                           << samples[i].dump();
  }
  std::vector<double> lags_ms;
  for (const auto& r : EventsNamed(out, "refused")) {
    const std::string reason = r.value("reason", "");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(
        reason, m,
        std::regex(
            R"(the arm's newest reading is (\d+) ms from the head's \(more than --pair-tolerance-s\))")))
        << reason;
    lags_ms.push_back(std::stod(m[1]));
    const std::uint64_t frame = r.value("last_record", std::uint64_t{0}) / 2;
    EXPECT_TRUE(lagging(frame / kEyePeriod)) << r.dump();
  }
  ASSERT_GE(lags_ms.size(), 2u) << "each lagging hold refused\n" << out;
  for (const double lag : lags_ms) EXPECT_GT(lag, 100.0) << "beyond the default 0.1 s";
  std::printf("arm lagging the head: %zu refusals, lags %.0f..%.0f ms\n", lags_ms.size(),
              *std::min_element(lags_ms.begin(), lags_ms.end()),
              *std::max_element(lags_ms.begin(), lags_ms.end()));
}

// A cut and a resume: the Fastrak's cable is pulled inside the sixth hold, after five durable
// alignments (exit 1, "run the same command again"); the same command with the devices back
// resumes at seq 5 and continues the marker order at marker 6 (not marker 1 again), each sample
// on the marker the simulated user is at, and ends when every marker has its two depths: 18
// alignments in all, as without the cut.
TEST_F(AcquireEyeCliTest, AResumedSessionContinuesTheMarkerOrderWhereItStopped) {
  truth_.X_phantom_transmitter = sim::SimulateRawLink(*phantom_, phantom_options_,
                                                      [] {
                                                        sim::RawLinkSimOptions o;
                                                        o.samples = 10;
                                                        return o;
                                                      }())
                                     .truth.X_phantom_transmitter;
  const std::vector<EyeHold> all = Holds(Eigen::Vector3d(-31.6, -42.0, 24.0), 7, 18);
  // One run of acquire on the holds from `first` on, the line pulled after `frames` frames.
  const auto run = [&](std::size_t first, std::uint64_t frames, std::string* out) {
    const std::vector<EyeHold> holds(all.begin() + static_cast<long>(first), all.end());
    sim::SimulatedFastrakOptions fastrak_options;
    fastrak_options.paced_by_reader = true;
    fastrak_options.disconnect_after_frames = frames;
    std::unique_ptr<sim::DrivenArmStream> arm;
    fastrak_options.on_frame = [&arm](std::uint64_t f) { arm->Send(f); };
    sim::ArmStreamOptions arm_options;
    arm_options.period_us = 16667;
    arm = std::make_unique<sim::DrivenArmStream>(sim::EyeHoldArm(holds), arm_options);
    sim::SimulatedFastrak fake(
        sim::EyeHoldTruth(holds, 2, Eigen::Isometry3d(Eigen::Translation3d(250, 0, 100))),
        fastrak_options);
    return Client(Acquire("left", fake, arm->port(), "--auto --no-solve --device-timeout-s 1"),
                  out);
  };
  std::string out;
  ASSERT_EQ(run(0, 5 * kEyePeriod + 6, &out), 1) << out;
  EXPECT_NE(out.find("run the same command again to resume"), std::string::npos) << out;
  ASSERT_EQ(EventsNamed(out, "sample").size(), 5u) << out;

  ASSERT_EQ(run(5, 2 * 13 * kEyePeriod, &out), 0) << out;
  EXPECT_EQ(EventsNamed(out, "start").at(0).value("resumed_from_seq", -1), 5) << out;
  const auto guidance = EventsNamed(out, "guidance");
  ASSERT_FALSE(guidance.empty());
  EXPECT_NE(guidance[0].value("message", "").find("marker 6 at (0.0, 150.0) mm"), std::string::npos)
      << guidance[0].dump();
  const auto samples = EventsNamed(out, "sample");
  ASSERT_EQ(samples.size(), 13u) << out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].value("seq", -1), static_cast<int>(5 + i));
    EXPECT_EQ(samples[i].value("marker", 0u), (5 + i) % 9 + 1) << samples[i].dump();
    const std::uint64_t frame = samples[i].value("last_record", std::uint64_t{0}) / 2;
    EXPECT_EQ(frame / kEyePeriod, i) << "sample " << 5 + i << " of its own hold";
  }
  EXPECT_EQ(samples.back().value("markers_complete", 0), 9) << samples.back().dump();
  EXPECT_EQ(EventsNamed(out, "end").at(0).value("samples", 0), 18) << out;
}

TEST_F(AcquireEyeCliTest, UsageErrorsNameTheOption) {
  std::string out;
  const std::string base = "acquire --kind eye-alignment --session s --tracker fastrak:/dev/null ";
  EXPECT_EQ(Client(base + "--user u --head-station 2 --phantom tcp:127.0.0.1:1", &out), 2) << out;
  EXPECT_NE(out.find("--eye left"), std::string::npos) << out;
  EXPECT_EQ(Client(base + "--eye left --head-station 2 --phantom tcp:127.0.0.1:1", &out), 2);
  EXPECT_NE(out.find("--user"), std::string::npos) << out;
  EXPECT_EQ(Client(base + "--eye left --user u --phantom tcp:127.0.0.1:1", &out), 2);
  EXPECT_NE(out.find("--head-station 1..4"), std::string::npos) << out;
  EXPECT_EQ(Client(base + "--eye left --user u --head-station 2", &out), 2);
  EXPECT_NE(out.find("needs --phantom"), std::string::npos) << out;
}

}  // namespace
}  // namespace colocate
