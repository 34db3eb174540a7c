// Solve(): resolves a job's sessions against storage, checks its scope, and dispatches to the
// solve of its kind. Every refusal becomes an outcome naming the field or session.
#include "server/solve/solve.hpp"

#include <new>
#include <set>
#include <stdexcept>

#include "server/solve/solve_support.hpp"
#include "storage/errors.hpp"
#include "storage/names.hpp"

namespace colocate::server {
namespace {

using solve_detail::ResolvedJob;
using solve_detail::SolveFailure;

[[noreturn]] void Refuse(SolveStatus status, const std::string& message) {
  throw SolveFailure(status, message);
}

storage::Scope ScopeOf(const SolveJob& job) {
  if (job.user && job.application) return storage::Scope::kUserApplication;
  if (job.user) return storage::Scope::kUser;
  if (job.application) return storage::Scope::kApplication;
  return storage::Scope::kDevice;
}

void CheckScope(const SolveJob& job) {
  const std::string kind = storage::ToString(job.kind);
  const bool device_only =
      job.kind == storage::ResultKind::kPhantom || job.kind == storage::ResultKind::kTracker ||
      job.kind == storage::ResultKind::kScreen || job.kind == storage::ResultKind::kProjector;
  if (device_only && job.user) {
    Refuse(SolveStatus::kInvalidArgument,
           "user: " + kind + " results belong to the workbench's device, not to a user");
  }
  if (device_only && job.application) {
    Refuse(SolveStatus::kInvalidArgument,
           "application: " + kind +
               " results belong to the workbench's device, not to an application");
  }
  if (job.kind == storage::ResultKind::kView && !job.user) {
    Refuse(SolveStatus::kInvalidArgument, "user: view results (eye offsets) need a user");
  }
  if (job.kind == storage::ResultKind::kWorld && !job.application) {
    Refuse(SolveStatus::kInvalidArgument, "application: world frames need an application");
  }
}

// A session's user (or application) must be the job's: data recorded for someone becomes
// nobody else's result. A session recorded without one may serve any scope.
void CheckOwner(const storage::SessionInfo& session, const std::optional<std::string>& recorded,
                const std::optional<std::string>& wanted, const char* what) {
  if (!recorded || recorded == wanted) return;
  const std::string name = "session '" + session.spec.name + "'";
  if (!wanted) {
    Refuse(SolveStatus::kInvalidArgument, name + ": recorded for " + what + " '" + *recorded +
                                              "'; solve it with " + what + " '" + *recorded + "'");
  }
  Refuse(SolveStatus::kInvalidArgument,
         name + ": recorded for " + what + " '" + *recorded + "', not '" + *wanted + "'");
}

ResolvedJob Resolve(storage::Reader& reader, const SolveJob& job,
                    const ActivationThresholds& thresholds) {
  ResolvedJob resolved;
  resolved.job = &job;
  resolved.thresholds = &thresholds;
  resolved.reader = &reader;
  if (job.workbench.empty()) Refuse(SolveStatus::kInvalidArgument, "workbench: empty");
  if (job.sessions.empty()) {
    Refuse(SolveStatus::kInvalidArgument, "sessions: at least one session is needed");
  }
  if (job.user && job.user->empty()) Refuse(SolveStatus::kInvalidArgument, "user: empty");
  if (job.application && job.application->empty()) {
    Refuse(SolveStatus::kInvalidArgument, "application: empty");
  }
  CheckScope(job);
  if (job.kind != storage::ResultKind::kPhantom) {
    if (!job.mode.empty() && job.mode != "full") {
      Refuse(SolveStatus::kInvalidArgument,
             "mode: '" + job.mode + "' applies to PHANToM solves only");
    }
    if (!job.model_json.empty()) {
      Refuse(SolveStatus::kInvalidArgument, "model_json: only PHANToM solves start from a model");
    }
  }

  const storage::MeasurementKind wanted = storage::MeasurementKindFor(job.kind);
  std::set<std::string> seen;
  std::int64_t total_samples = 0;
  for (const std::string& name : job.sessions) {
    const std::string where = "session '" + name + "'";
    if (!seen.insert(name).second) Refuse(SolveStatus::kInvalidArgument, where + ": listed twice");
    const std::optional<storage::SessionInfo> session = reader.FindSession(name);
    if (!session) Refuse(SolveStatus::kNotFound, where + ": no such session");
    if (session->spec.kind != wanted) {
      Refuse(SolveStatus::kInvalidArgument,
             where + ": holds " + storage::ToString(session->spec.kind) + " measurements; a " +
                 storage::ToString(job.kind) + " solve needs " + storage::ToString(wanted));
    }
    if (session->spec.workbench != job.workbench) {
      Refuse(SolveStatus::kInvalidArgument, where + ": belongs to workbench '" +
                                                session->spec.workbench + "', not '" +
                                                job.workbench + "'");
    }
    CheckOwner(*session, session->spec.user, job.user, "user");
    CheckOwner(*session, session->spec.application, job.application, "application");
    if (!resolved.sessions.empty() && ScopeOf(job) == storage::Scope::kDevice &&
        session->spec.device != resolved.sessions.front().spec.device) {
      Refuse(SolveStatus::kInvalidArgument, where + ": recorded with device '" +
                                                session->spec.device + "', session '" +
                                                resolved.sessions.front().spec.name + "' with '" +
                                                resolved.sessions.front().spec.device +
                                                "': a device result comes from one device");
    }
    total_samples += session->sample_count;
    if (total_samples > MaxSolveSamples(job.kind)) {
      Refuse(SolveStatus::kInvalidArgument, "sessions: " + std::to_string(total_samples) +
                                                " samples, more than the " +
                                                std::to_string(MaxSolveSamples(job.kind)) + " a " +
                                                storage::ToString(job.kind) + " solve takes");
    }
    std::vector<storage::Sample> samples = reader.SessionSamples(session->id);
    if (samples.empty()) Refuse(SolveStatus::kDegenerateData, where + ": holds no samples");
    resolved.samples.insert(resolved.samples.end(), samples.begin(), samples.end());
    resolved.sessions.push_back(*session);
    resolved.where += (resolved.where.empty() ? "" : ", ") + ("'" + name + "'");
  }
  resolved.where = (job.sessions.size() == 1 ? "session " : "sessions ") + resolved.where;

  resolved.slot.kind = job.kind;
  resolved.slot.scope = ScopeOf(job);
  if (resolved.slot.scope == storage::Scope::kDevice) {
    resolved.slot.workbench = job.workbench;
    resolved.slot.device = resolved.sessions.front().spec.device;
  }
  resolved.slot.user = job.user.value_or("");
  resolved.slot.application = job.application.value_or("");
  return resolved;
}

SolveOutcome Dispatch(const ResolvedJob& job) {
  switch (job.job->kind) {
    case storage::ResultKind::kPhantom:
      return solve_detail::SolvePhantom(job);
    case storage::ResultKind::kTracker:
      return solve_detail::SolveTracker(job);
    case storage::ResultKind::kPivot:
      return solve_detail::SolvePivot(job);
    case storage::ResultKind::kTouch:
      return solve_detail::SolveTouch(job);
    case storage::ResultKind::kView:
      return solve_detail::SolveView(job);
    case storage::ResultKind::kWorld:
      return solve_detail::SolveWorld(job);
    case storage::ResultKind::kScreen:
      return solve_detail::SolveScreen(job);
    case storage::ResultKind::kProjector:
      return solve_detail::SolveProjector(job);
  }
  Refuse(SolveStatus::kInvalidArgument, "kind: unknown result kind");
}

SolveOutcome Failed(SolveStatus status, const std::string& message) {
  SolveOutcome outcome;
  outcome.status = status;
  outcome.message = message;
  return outcome;
}

}  // namespace

std::int64_t MaxSolveSamples(storage::ResultKind kind) {
  return kind == storage::ResultKind::kTracker ? 200000 : 10000;
}

const char* ToString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kOk:
      return "ok";
    case SolveStatus::kInvalidArgument:
      return "invalid-argument";
    case SolveStatus::kNotFound:
      return "not-found";
    case SolveStatus::kDegenerateData:
      return "degenerate-data";
    case SolveStatus::kValidationFailed:
      return "validation-failed";
    case SolveStatus::kInternalError:
      return "internal-error";
  }
  return "unknown";
}

SolveOutcome Solve(storage::Reader& reader, const SolveJob& job,
                   const ActivationThresholds& thresholds,
                   const calib::NoiseModel& workbench_noise) {
  try {
    // One snapshot: the sessions, their samples and the results a solve starts from (the active
    // PHANToM model, the other eye) are read from the same committed state. A caller that holds
    // a snapshot of its own keeps it (and the solve reads within it).
    bool own_snapshot = true;
    try {
      reader.BeginSnapshot();
    } catch (const std::logic_error&) {
      own_snapshot = false;
    }
    struct EndSnapshot {
      storage::Reader& reader;
      bool own;
      ~EndSnapshot() {
        if (!own) return;
        try {
          reader.EndSnapshot();
        } catch (...) {  // ending a read transaction cannot lose anything that was read
        }
      }
    } end_snapshot{reader, own_snapshot};
    ResolvedJob resolved = Resolve(reader, job, thresholds);
    resolved.noise = &workbench_noise;
    return Dispatch(resolved);
  } catch (const SolveFailure& failure) {
    return Failed(failure.status(), failure.what());
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const storage::StorageError& e) {
    return Failed(SolveStatus::kInternalError, std::string("storage: ") + e.what());
  } catch (const std::invalid_argument& e) {
    // Storage refusing a query argument (a name that is not valid UTF-8, too long, ...).
    return Failed(SolveStatus::kInvalidArgument, e.what());
  } catch (const std::exception& e) {
    return Failed(SolveStatus::kInternalError,
                  std::string(storage::ToString(job.kind)) + " solve: " + e.what());
  }
}

}  // namespace colocate::server
