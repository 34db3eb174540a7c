#pragma once

#include <memory>
#include <string>

#include "calib/phantom/validation.hpp"
#include "calib/registration/eye_calibration.hpp"
#include "calib/registration/head_frame.hpp"
#include "calib/registration/pivot_calibration.hpp"
#include "calib/registration/screen_registration.hpp"
#include "calib/registration/touch_hotspot.hpp"
#include "calib/registration/world_frame.hpp"
#include "calib/tracker/tracker_calibration.hpp"
#include "clients/io/json_file.hpp"
#include "storage/reader.hpp"
#include "storage/store.hpp"
#include "tests/storage/storage_test_support.hpp"

// A workbench calibrated with the real calibration code on simulated devices (fixed seeds), its
// results stored through a real storage::Store in a temporary directory in the JSON forms the
// solvers store (clients/io). Built once per test program: the calibrations take seconds.
namespace colocate::server::testing {

struct CalibratedWorkbench {
  storage::testing::TempDir dir;
  std::string db_path;
  std::unique_ptr<storage::Store> store;

  // bench-1: phantom-1, tracker-1, screen-1; bench-2: screen-2 only.
  calib::ValidatedCalibration phantom;  // active (full); a nominal-table candidate also stored
  calib::TrackerCalibration tracker;
  calib::ScreenRegistration screen;    // bench-1
  calib::ScreenRegistration screen_2;  // bench-2
  calib::PivotCalibration pivot;       // device scope, tracker-1
  calib::TouchHotspot touch;           // user scope, ana
  calib::EyeCalibration ana_eyes[2];   // left, right; with ana's head frame
  calib::HeadFrame ana_head;
  calib::EyeCalibration ben_left;   // ben has only his left eye calibrated
  calib::WorldFrame surgery_frame;  // application surgery-sim, right-handed
  calib::WorldFrame sculpt_frame;   // application sculpt, left-handed
  Eigen::Vector3d ana_true_eyes[2];

  std::int64_t phantom_id = 0, phantom_candidate_id = 0, tracker_id = 0, screen_id = 0,
               screen_2_id = 0, pivot_id = 0, touch_id = 0, ana_eye_ids[2] = {0, 0},
               ana_head_id = 0, ben_left_id = 0, surgery_id = 0, sculpt_id = 0;

  CalibratedWorkbench();
  // Stores an estimate (device scope needs workbench and device) active, returns its id.
  std::int64_t Store(const storage::ResultSlot& slot, const io::Json& estimate,
                     storage::ResultStatus status = storage::ResultStatus::kActive);
  storage::Profile Profile(const std::string& user, const std::string& application);
};

}  // namespace colocate::server::testing
