#pragma once

#include <array>
#include <cstddef>

#include "idl/wire/wire.hpp"

// Internal to colocate_wire: the record of every measurement kind in both directions, and the
// batch's sequences by kind. The From* functions do no checks beyond the enum range (eye),
// thrown as WireError with a field path relative to the record ("eye"); the value checks are
// storage::ValidateMeasurementFields.
namespace colocate::wire::internal {

// The name of the MeasurementBatch sequence of each storage::MeasurementKind, by index.
inline constexpr std::array<const char*, storage::kMeasurementKindCount> kSequenceNames = {
    "phantom_grid_samples", "tracker_link_samples",  "pivot_pose_samples",
    "touch_point_samples",  "eye_alignment_samples", "world_points_samples",
    "screen_point_samples", "projector_grid_samples"};

// The sizes of the sequences, by storage::MeasurementKind index.
std::array<std::size_t, storage::kMeasurementKindCount> SequenceSizes(const MeasurementBatch& b);

// Storage to wire. Throw std::invalid_argument when an integer does not fit the IDL's long
// (grid, index).
PhantomGridRecord ToRecord(const storage::PhantomGridSample& m);
TrackerLinkRecord ToRecord(const storage::TrackerLinkSample& m);
PivotPoseRecord ToRecord(const storage::PivotPose& m);
TouchPointRecord ToRecord(const storage::TouchPoint& m);
EyeAlignmentRecord ToRecord(const storage::EyeAlignment& m);
WorldPointsRecord ToRecord(const storage::WorldPoints& m);
ScreenPointRecord ToRecord(const storage::ScreenPoint& m);
ProjectorGridRecord ToRecord(const storage::ProjectorGridPoint& m);

// Wire to storage.
storage::PhantomGridSample FromRecord(const PhantomGridRecord& r);
storage::TrackerLinkSample FromRecord(const TrackerLinkRecord& r);
storage::PivotPose FromRecord(const PivotPoseRecord& r);
storage::TouchPoint FromRecord(const TouchPointRecord& r);
storage::EyeAlignment FromRecord(const EyeAlignmentRecord& r);
storage::WorldPoints FromRecord(const WorldPointsRecord& r);
storage::ScreenPoint FromRecord(const ScreenPointRecord& r);
storage::ProjectorGridPoint FromRecord(const ProjectorGridRecord& r);

}  // namespace colocate::wire::internal
