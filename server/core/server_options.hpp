#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "calib/solver/noise_model.hpp"
#include "calib/visual/colocation_prediction.hpp"
#include "idl/dds/participant.hpp"
#include "server/solve/solve.hpp"

namespace colocate::server {

// How a CalibrationServer runs. Defaults are those of `colocate-server`.
struct ServerOptions {
  // The SQLite database (created when missing, migrated when older). Required.
  std::string db_path;
  // The workbench this server serves: registered at start; sessions and solves naming another
  // workbench are refused. Default "bench-1".
  std::string workbench = "bench-1";
  // The DDS participant: loopback only unless participant.profiles_file (or the environment's
  // FASTRTPS_DEFAULT_PROFILES_FILE) names a deployment profile.
  dds::ParticipantOptions participant;
  // Threads running solves, each with its own database reader. Default 2 (the machines have 2
  // cores); a slow solve never holds up ingest, administration or the other solver thread.
  int solver_threads = 2;
  // Requests queued beyond these are answered STATUS_BUSY at once. Defaults 256 batches
  // (256 000 samples at most) and 64 solves, and by bytes (each request's serialised size; a
  // batch is at most dds::kMaxBatchBytes, a solve request dds::kMaxSolveRequestBytes): 64 MiB
  // of batches and 32 MiB of solve requests, so that a flood of the largest requests the
  // transport lets through holds at most that much memory.
  std::size_t max_queued_batches = 256;
  std::size_t max_queued_solves = 64;
  std::size_t max_queued_admin = 64;
  std::size_t max_queued_batch_bytes = 64u << 20;
  std::size_t max_queued_solve_bytes = 32u << 20;
  // Thresholds a result must pass to be activated (else it stays a candidate).
  ActivationThresholds thresholds;
  // `--noise-model FILE.json` (server/solve/noise_model_file.hpp): this workbench's declared
  // device noise, which every solve's residual tests are against (each solve's `noise` option
  // overrides it key by key) and which every result records. Default calib::NoiseModel's (the
  // paper's and the data sheets' figures). Validated at start.
  calib::NoiseModel noise_model;
  // The key of this server's ServerStatus; empty: "colocate-server/<workbench>".
  std::string server_id;
  // A republication that failed (the database could not be read, or the writer refused a key)
  // is tried again after republish_retry_ms, then after twice as long each time up to
  // republish_retry_max_ms, until one succeeds: without waiting for the next change, so that
  // a stored and acknowledged result reaches the applications. Defaults 1000 and 60 000 ms.
  int republish_retry_ms = 1000;
  int republish_retry_max_ms = 60'000;
  // Fault injection for tests (empty in colocate-server): called at the start of every
  // republication after the one at start-up; what it throws stands for a failed database
  // read or DDS write, and is handled as they are.
  std::function<void()> before_republish;
  // `--viewing-geometry FILE.json` (server/publish/viewing_geometry.hpp): where this workbench's
  // users' heads and the PHANToM's tips are, over which each profile's predicted colocation
  // error is evaluated. Default calib::ColocationGeometry's, a seated user of the paper's
  // workbench. Validated at start (CalibrationServer refuses an invalid one).
  calib::ColocationGeometry viewing_geometry;
  // `--recorder-users FILE`: recorder identities tied to users (format: recorder_users.hpp).
  // Needs participant.security_identity_dir. Empty (the default): no identity is tied.
  std::string recorder_users_file;
};

}  // namespace colocate::server
