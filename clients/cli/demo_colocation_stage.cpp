// The last stage of `colocate demo`: colocation, the paper's end product. Held-out readings of
// each user (a raw head reading and the PHANToM's joint readings) go through the chain the
// server publishes, and the point the user perceives (paper section 5 in three dimensions,
// calib/visual/colocation.hpp) is compared with the true tip: nominal chain against calibrated,
// and what each stage still contributes (the calibrated chain with that stage made perfect).
#include <cmath>
#include <cstdio>
#include <iostream>

#include "calib/phantom/phantom_model.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "calib/visual/colocation.hpp"
#include "clients/cli/demo_stages.hpp"
#include "clients/lib/apply.hpp"
#include "clients/lib/device_state_subscription.hpp"
#include "clients/lib/profile_subscription.hpp"

namespace colocate::cli {
namespace {

// One way of composing the chain: each part calibrated, nominal (what a user has without
// calibration) or true.
struct Chain {
  calib::PhantomModel phantom;
  Eigen::Isometry3d X_screen_phantom = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_phantom_transmitter = Eigen::Isometry3d::Identity();
  const calib::CorrectionTable* table = nullptr;  // none: readings are only registered
  bool true_head = false;  // a perfect tracker: the head receiver where it truly is
  Eigen::Vector3d p_head_left_eye = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_head_right_eye = Eigen::Vector3d::Zero();
  // The projector: the linearisation the application draws through (none: drawn as meant), and
  // whether the display is perfect (images appear where commanded, not where the true
  // projector distortion puts them).
  const calib::ProjectorCorrection* projector = nullptr;
  bool perfect_display = false;
};

// Where an image meant for a screen point appears: drawn through the chain's correction, shown
// by the true projector.
calib::DisplayMap DisplayOf(const Chain& chain, const sim::SimulatedWorkbench& wb) {
  if (chain.perfect_display) return {};
  return [&chain, &wb](const Eigen::Vector2d& p_screen_intended) {
    const Eigen::Vector2d commanded =
        chain.projector != nullptr ? chain.projector->Apply(p_screen_intended) : p_screen_intended;
    return wb.projector.distortion.Apply(commanded);
  };
}

calib::ColocationSummary Colocation(const Chain& chain, const sim::SimulatedWorkbench& wb,
                                    const std::vector<sim::HeldOutReading>& readings) {
  std::vector<double> errors;
  errors.reserve(readings.size());
  const calib::DisplayMap display = DisplayOf(chain, wb);
  for (const sim::HeldOutReading& r : readings) {
    Eigen::Isometry3d X_phantom_head;
    if (chain.true_head) {
      X_phantom_head = wb.truth.X_phantom_screen * r.X_screen_head;
    } else if (chain.table != nullptr) {
      X_phantom_head =
          calib::CorrectToPhantomFrame(chain.table->View(), chain.X_phantom_transmitter,
                                       r.X_transmitter_head_measured)
              .X_phantom_receiver;
    } else {
      X_phantom_head = chain.X_phantom_transmitter * r.X_transmitter_head_measured;
    }
    const Eigen::Isometry3d X_screen_head = chain.X_screen_phantom * X_phantom_head;
    const calib::StereoEyes modelled{X_screen_head * chain.p_head_left_eye,
                                     X_screen_head * chain.p_head_right_eye};
    const Eigen::Vector3d p_screen_drawn =
        chain.X_screen_phantom * calib::TipPositionFromReadings(chain.phantom, r.psi_rad);
    errors.push_back(calib::ColocationError({r.p_screen_left_eye, r.p_screen_right_eye}, modelled,
                                            p_screen_drawn, r.p_screen_tip, display));
  }
  return calib::SummarizeColocation(errors);
}

// The transmitter's placement as measured by hand: 14 mm and 2 degrees off (the paper's
// Table 1 gives 10-50 mm for Tracker-to-PHANToM without calibration).
Eigen::Isometry3d ByHand(const Eigen::Isometry3d& X) {
  Eigen::Isometry3d out = X;
  out.translation() += Eigen::Vector3d(8.0, -6.0, 10.0);
  out.linear() =
      Eigen::AngleAxisd(calib::DegToRad(2.0), Eigen::Vector3d(1, 1, 0).normalized()) * X.linear();
  return out;
}

// The published chain exactly as an application applies it (the client library's calls).
calib::ColocationSummary PublishedColocation(const client::Profile& profile,
                                             const client::DeviceCalibration& device,
                                             const sim::SimulatedWorkbench& wb,
                                             const std::vector<sim::HeldOutReading>& readings) {
  // The application draws each image through the client library's projector correction; the
  // true projector shows it.
  const calib::DisplayMap display = [&](const Eigen::Vector2d& p_screen_intended) {
    return wb.projector.distortion.Apply(
        client::PredistortForProjector(device, p_screen_intended).p_screen_commanded_mm);
  };
  std::vector<double> errors;
  errors.reserve(readings.size());
  for (const sim::HeldOutReading& r : readings) {
    const client::ScreenEyes eyes =
        client::EyesInScreen(profile, device, r.X_transmitter_head_measured);
    const Eigen::Vector3d drawn = client::PhantomTipInScreen(device, r.psi_rad);
    errors.push_back(calib::ColocationError({r.p_screen_left_eye, r.p_screen_right_eye},
                                            {*eyes.p_screen_left_eye, *eyes.p_screen_right_eye},
                                            drawn, r.p_screen_tip, display));
  }
  return calib::SummarizeColocation(errors);
}

void PrintRow(DemoContext& context, const std::string& user, const std::string& label,
              const calib::ColocationSummary& s) {
  char line[200];
  std::snprintf(line, sizeof line, "  %-44s rms %6.2f  median %6.2f  max %6.2f mm\n", label.c_str(),
                s.metrics.rms_mm, s.median_mm, s.metrics.max_mm);
  std::cout << line;
  if (context.summary) {
    std::string name = label;
    name.erase(0, name.find_first_not_of(' '));
    context.summary->colocation.push_back({{"user", user},
                                           {"chain", name},
                                           {"rms_mm", s.metrics.rms_mm},
                                           {"median_mm", s.median_mm},
                                           {"max_mm", s.metrics.max_mm}});
  }
}

// What the profile predicts (every stage's declared uncertainty propagated through the chain),
// beside what the demo measured against the truth.
void PrintPrediction(DemoContext& context, const std::string& user,
                     const client::Profile& profile) {
  if (!profile.predicted_colocation) {
    std::cout << "  predicted by the profile: none (" << profile.predicted_colocation_missing
              << ")\n";
    return;
  }
  const client::PredictedColocation& p = *profile.predicted_colocation;
  char line[240];
  std::snprintf(
      line, sizeof line,
      "  %-44s rms %6.2f  95%%    %6.2f mm\n"
      "    shares: PHANToM %.2f, screen %.2f, tracker %.2f, eyes %.2f, projector %.2f mm\n",
      "predicted by the profile", p.rms_mm, p.p95_mm, p.phantom_mm, p.screen_mm, p.tracker_mm,
      p.eyes_mm, p.projector_mm);
  std::cout << line;
  if (context.summary) {
    context.summary->colocation.push_back({{"user", user},
                                           {"chain", "predicted by the profile"},
                                           {"rms_mm", p.rms_mm},
                                           {"p95_mm", p.p95_mm},
                                           {"phantom_mm", p.phantom_mm},
                                           {"screen_mm", p.screen_mm},
                                           {"tracker_mm", p.tracker_mm},
                                           {"eyes_mm", p.eyes_mm},
                                           {"projector_mm", p.projector_mm}});
  }
}

}  // namespace

void RunColocationStage(DemoContext& context) {
  std::cout << "\n[colocation] the PHANToM tip and the image the user sees of it (paper 1, 5)\n";
  const sim::SimulatedWorkbench& wb = *context.simulated;
  client::DeviceStateSubscription devices(context.connection, context.workbench);
  const auto device = devices.WaitFor(kDemoTimeout);
  if (!device || !device->phantom || !device->screen || !device->tracker_registration ||
      !device->projector) {
    throw std::runtime_error("the server publishes no complete device state");
  }
  for (std::size_t k = 0; k < wb.users.size(); ++k) {
    const sim::SimulatedEyeUser& user = wb.users[k];
    client::ProfileSubscription profiles(context.connection, user.name, "");
    const std::optional<client::Profile> profile = profiles.WaitFor(kDemoTimeout);
    if (!profile || !profile->left_eye || !profile->right_eye) {
      throw std::runtime_error("the server publishes no eyes for " + user.name);
    }
    Chain calibrated;
    calibrated.phantom = *device->phantom;
    calibrated.X_screen_phantom = device->screen->X_screen_phantom;
    calibrated.X_phantom_transmitter = device->tracker_registration->X_phantom_transmitter;
    calibrated.table = device->tracker_correction ? &*device->tracker_correction : nullptr;
    calibrated.p_head_left_eye = profile->left_eye->p_receiver_eye;
    calibrated.p_head_right_eye = profile->right_eye->p_receiver_eye;
    calibrated.projector = &device->projector->correction;

    Chain nominal;
    nominal.phantom = wb.phantom.data().model;  // MODEL.json: nominal rows, a rough base
    nominal.X_screen_phantom = sim::BenchScreenPose(wb.phantom_options, 0.0).inverse();
    nominal.X_phantom_transmitter = ByHand(wb.truth.X_phantom_transmitter);
    nominal.p_head_left_eye = TextbookEye(true);
    nominal.p_head_right_eye = TextbookEye(false);

    const std::vector<sim::HeldOutReading>& readings = wb.readings[k];
    std::cout << "  " << user.name << ": " << readings.size()
              << " held-out frames (random true tips in front of the screen, random head poses)\n";
    // The calibrated row is what an application gets; the budget rows recompose the same
    // chain with one part replaced, and must agree with it when nothing is replaced.
    const calib::ColocationSummary published = PublishedColocation(*profile, *device, wb, readings);
    const calib::ColocationSummary recomposed = Colocation(calibrated, wb, readings);
    if (std::abs(published.metrics.rms_mm - recomposed.metrics.rms_mm) > 1e-9) {
      throw std::logic_error("the demo's recomposed chain disagrees with the client library");
    }
    PrintRow(context, user.name, "nominal (no calibration)", Colocation(nominal, wb, readings));
    PrintRow(context, user.name, "calibrated (the published chain)", published);
    PrintPrediction(context, user.name, *profile);
    // What each stage still contributes: the calibrated chain with that stage perfect.
    Chain perfect = calibrated;
    calib::PhantomModel true_model = calibrated.phantom;
    true_model.table = wb.phantom.data().truth;
    perfect.phantom = true_model;
    PrintRow(context, user.name, "  with a perfect PHANToM table",
             Colocation(perfect, wb, readings));
    perfect = calibrated;
    perfect.X_screen_phantom = wb.truth.X_phantom_screen.inverse();
    PrintRow(context, user.name, "  with a perfect screen registration",
             Colocation(perfect, wb, readings));
    perfect = calibrated;
    perfect.true_head = true;
    PrintRow(context, user.name, "  with a perfect tracker (head pose)",
             Colocation(perfect, wb, readings));
    perfect = calibrated;
    perfect.perfect_display = true;
    PrintRow(context, user.name, "  with a perfect projector linearisation",
             Colocation(perfect, wb, readings));
    perfect = calibrated;
    perfect.p_head_left_eye = user.p_head_left_eye;
    perfect.p_head_right_eye = user.p_head_right_eye;
    PrintRow(context, user.name, "  with perfect eye offsets", Colocation(perfect, wb, readings));
  }
}

}  // namespace colocate::cli
