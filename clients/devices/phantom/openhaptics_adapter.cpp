// colocate-openhaptics-adapter: an example adapter from SensAble/3D Systems OpenHaptics (HDAPI)
// to Colocate's joint stream (joint_stream.hpp). Built only where OpenHaptics is installed (see
// clients/devices/CMakeLists.txt); it is an example to adapt to your installation, not tested
// here (the SDK is proprietary and not packaged).
//
//   mkfifo /tmp/joints && colocate-openhaptics-adapter [RATE_HZ] > /tmp/joints &
//   colocate acquire --phantom stream:/tmp/joints ...
//
// The mapping to psi1..psi6 (the model file's table, calib/phantom/README.md):
// - psi1..psi3 = HD_CURRENT_JOINT_ANGLES[0..2]: base (turret), shoulder (thigh), elbow (shin).
//   OpenHaptics reports the elbow measured from the base through the PHANToM's parallel
//   linkage, i.e. absolute: the adapter sends it as it is and writes the header
//   `joint3=absolute`; the model file must say "joint3": "absolute" (the calibration then
//   takes psi3 - psi2).
// - psi4..psi6 = HD_CURRENT_GIMBAL_ANGLES[0..2]: the gimbal's yaw, pitch and roll.
// - Signs: kSign below multiplies each reading. OpenHaptics' positive directions need not be
//   the table's (a positive psi_j turns joint j about the table's z_j axis): check each joint
//   once by moving it alone and watching the tip predicted by `colocate phantom predict`; the
//   calibration's offsets gamma1..gamma6 absorb the zeros, never a sign.
// - buttons = HD_CURRENT_BUTTONS (bit 0: the stylus button).
#include <HD/hd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "clients/devices/phantom/joint_stream.hpp"

namespace {

constexpr double kSign[6] = {+1.0, +1.0, +1.0, +1.0, +1.0, +1.0};

struct Reading {
  HDdouble joints[3];
  HDdouble gimbal[3];
  HDint buttons;
};

HDCallbackCode HDCALLBACK ReadDevice(void* data) {
  auto* r = static_cast<Reading*>(data);
  hdBeginFrame(hdGetCurrentDevice());
  hdGetDoublev(HD_CURRENT_JOINT_ANGLES, r->joints);
  hdGetDoublev(HD_CURRENT_GIMBAL_ANGLES, r->gimbal);
  hdGetIntegerv(HD_CURRENT_BUTTONS, &r->buttons);
  hdEndFrame(hdGetCurrentDevice());
  return HD_CALLBACK_DONE;
}

}  // namespace

int main(int argc, char** argv) {
  const double rate_hz = argc > 1 ? std::atof(argv[1]) : 100.0;
  if (!(rate_hz > 0 && rate_hz <= 1000)) {
    std::fprintf(stderr, "colocate-openhaptics-adapter: RATE_HZ must be in (0, 1000]\n");
    return 2;
  }
  const HHD device = hdInitDevice(HD_DEFAULT_DEVICE);
  HDErrorInfo error = hdGetError();
  if (HD_DEVICE_ERROR(error)) {
    std::fprintf(stderr, "colocate-openhaptics-adapter: cannot initialise the device: %s\n",
                 hdGetErrorString(error.errorCode));
    return 1;
  }
  hdMakeCurrentDevice(device);
  hdStartScheduler();
  std::fputs(colocate::devices::phantom::JointStreamHeader(/*joint3_absolute=*/true).c_str(),
             stdout);
  const auto period = std::chrono::microseconds(static_cast<long>(1e6 / rate_hz));
  auto next = std::chrono::steady_clock::now();
  while (true) {
    Reading r{};
    hdScheduleSynchronous(ReadDevice, &r, HD_DEFAULT_SCHEDULER_PRIORITY);
    colocate::devices::phantom::JointSample s;
    s.t_us = std::chrono::duration_cast<std::chrono::microseconds>(
                 std::chrono::system_clock::now().time_since_epoch())
                 .count();
    for (int j = 0; j < 3; ++j) {
      s.psi_rad[static_cast<std::size_t>(j)] = kSign[j] * r.joints[j];
      s.psi_rad[static_cast<std::size_t>(j + 3)] = kSign[j + 3] * r.gimbal[j];
    }
    s.buttons = static_cast<unsigned>(r.buttons);
    if (std::fputs(colocate::devices::phantom::FormatJointLine(s).c_str(), stdout) < 0 ||
        std::fflush(stdout) != 0) {
      break;  // the reader went away
    }
    next += period;
    std::this_thread::sleep_until(next);
  }
  hdStopScheduler();
  hdDisableDevice(device);
  return 0;
}
