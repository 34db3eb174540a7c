// A tiny workbench application against the installed package: decodes a user profile, applies
// it to a head pose, subscribes (loopback; no server here, so no profile arrives) and reports.
#include <unistd.h>

#include <iostream>

#include "clients/lib/apply.hpp"
#include "clients/lib/profile_subscription.hpp"
#include "clients/lib/recorder.hpp"

int main() {
  using namespace colocate;
  UserProfile message;
  message.user("alice");
  EyeOffsetMsg eye;
  eye.present(true);
  eye.p_receiver_eye_mm({-31.6, -42.0, 24.0});
  message.left_eye(eye);
  const client::Profile profile = client::DecodeProfile(message);
  Eigen::Isometry3d X_world_receiver = Eigen::Isometry3d::Identity();
  X_world_receiver.translation() = Eigen::Vector3d(0.0, 0.0, 600.0);
  const auto eyes = client::EyePositionsInWorld(profile, X_world_receiver);
  if (!eyes.p_world_left_eye ||
      (*eyes.p_world_left_eye - Eigen::Vector3d(-31.6, -42.0, 624.0)).norm() > 1e-9) {
    std::cerr << "wrong eye position\n";
    return 1;
  }

  client::ConnectionOptions options;
  options.domain_id = 1 + static_cast<int>(::getpid() % 200);
  options.partition = "colocate-consumer-" + std::to_string(::getpid());
  options.use_environment_profiles = false;
  client::Connection connection(options);
  if (!connection.loopback_only()) return 1;
  client::ProfileSubscription subscription(connection, "alice", "sculpt");
  if (subscription.WaitFor(std::chrono::milliseconds(100))) {
    std::cerr << "a profile arrived without a server\n";
    return 1;
  }
  client::RecorderOptions recorder_options;
  recorder_options.server_timeout = std::chrono::milliseconds(200);
  client::Recorder recorder(connection, recorder_options);
  client::RecordSession session;
  session.session = "s";
  session.kind = storage::MeasurementKind::kPivot;
  session.device = "tracker";
  try {
    recorder.Record(session, {wire::WireSample{0, 0, storage::PivotPose{}}});
    return 1;
  } catch (const client::NoServerError& e) {
    std::cout << e.what() << "\n";
  }
  std::cout << "consumer ok\n";
  return 0;
}
