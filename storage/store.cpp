#include "storage/store.hpp"

#include "storage/store_impl.hpp"

namespace colocate::storage {

using detail::MeasurementRow;
using detail::OrNow;

std::int64_t NowMicroseconds() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Store::Store(const std::string& path, const StoreOptions& options)
    : impl_(std::make_unique<Impl>(path, options)) {}

Store::~Store() = default;

const std::string& Store::path() const { return impl_->db.path(); }

int Store::opened_schema_version() const { return impl_->version_before; }

Store::Durability Store::durability() {
  std::lock_guard lock(mutex_);
  return detail::ReadDurability(impl_->db);
}

std::int64_t Store::vm_steps() {
  std::lock_guard lock(mutex_);
  return impl_->db.VmSteps();
}

std::int64_t Store::AddWorkbench(const std::string& name, std::int64_t now_us) {
  std::lock_guard lock(mutex_);
  ValidateName(name, "workbench");
  Transaction transaction(impl_->db, Transaction::Kind::kImmediate);
  const auto id = impl_->Lookup(impl_->select_workbench, &impl_->insert_workbench, name, now_us);
  transaction.Commit();
  return *id;
}

std::int64_t Store::AddDevice(const std::string& workbench, DeviceKind kind,
                              const std::string& name, std::int64_t now_us) {
  std::lock_guard lock(mutex_);
  ValidateName(workbench, "workbench");
  ValidateName(name, "device");
  // The kinds' default names ("phantom", "tracker", ...) belong to their kinds: a tracker session
  // recorded with --device phantom must not register "phantom" as a tracker for good.
  for (const DeviceKind other :
       {DeviceKind::kPhantom, DeviceKind::kTracker, DeviceKind::kScreen, DeviceKind::kProjector}) {
    if (other != kind && name == ToString(other)) {
      throw std::invalid_argument("device '" + name + "': the default name of the " + name +
                                  " cannot name a " + ToString(kind) + " (use '" + ToString(kind) +
                                  "' or the " + ToString(kind) + "'s own name)");
    }
  }
  Impl& m = *impl_;
  Transaction transaction(m.db, Transaction::Kind::kImmediate);
  const auto bench = m.Lookup(m.select_workbench, nullptr, workbench, 0);
  if (!bench) throw std::invalid_argument("workbench: unknown workbench '" + workbench + "'");
  m.select_device.Reset();
  m.select_device.Bind(1, *bench).Bind(2, std::string_view(name));
  if (m.select_device.Step()) {
    if (m.select_device.Text(1) != ToString(kind)) {
      throw std::invalid_argument("device '" + name + "': exists as a " + m.select_device.Text(1) +
                                  ", not a " + ToString(kind));
    }
    return m.select_device.Int(0);
  }
  m.insert_device.Reset();
  m.insert_device.Bind(1, *bench)
      .Bind(2, std::string_view(ToString(kind)))
      .Bind(3, std::string_view(name))
      .Bind(4, OrNow(now_us))
      .Run();
  const auto id = m.db.LastInsertId();
  transaction.Commit();
  return id;
}

std::int64_t Store::AddUser(const std::string& name, std::int64_t now_us) {
  std::lock_guard lock(mutex_);
  Transaction transaction(impl_->db, Transaction::Kind::kImmediate);
  const auto id = impl_->UserId(name, true, now_us);
  transaction.Commit();
  return id;
}

std::int64_t Store::AddApplication(const std::string& name, std::int64_t now_us) {
  std::lock_guard lock(mutex_);
  Transaction transaction(impl_->db, Transaction::Kind::kImmediate);
  const auto id = impl_->ApplicationId(name, true, now_us);
  transaction.Commit();
  return id;
}

std::int64_t Store::OpenSession(const SessionSpec& spec) {
  std::lock_guard lock(mutex_);
  ValidateName(spec.name, "session");
  ValidateName(spec.client, "session.client");
  Impl& m = *impl_;
  Transaction transaction(m.db, Transaction::Kind::kImmediate);
  const std::int64_t device_id = m.DeviceId(spec.workbench, spec.device);
  std::optional<std::int64_t> user_id, app_id;
  if (spec.user) user_id = m.UserId(*spec.user, true);
  if (spec.application) app_id = m.ApplicationId(*spec.application, true);
  m.select_session.Reset();
  m.select_session.Bind(1, std::string_view(spec.name));
  if (m.select_session.Step()) {
    const Statement& s = m.select_session;
    auto differs = [&](const char* field) {
      return std::invalid_argument("session '" + spec.name + "': exists with another " + field);
    };
    if (s.Text(1) != ToString(spec.kind)) throw differs("kind");
    if (s.Int(2) != device_id) throw differs("device");
    if (s.OptionalInt(3) != user_id) throw differs("user");
    if (s.OptionalInt(4) != app_id) throw differs("application");
    if (s.Text(5) != spec.client) throw differs("client");
    return s.Int(0);
  }
  m.insert_session.Reset();
  m.insert_session.Bind(1, std::string_view(spec.name))
      .Bind(2, std::string_view(ToString(spec.kind)))
      .Bind(3, device_id)
      .Bind(4, user_id)
      .Bind(5, app_id)
      .Bind(6, std::string_view(spec.client))
      .Bind(7, OrNow(spec.started_us))
      .Run();
  const auto id = m.db.LastInsertId();
  transaction.Commit();
  m.session_kinds.emplace(id, spec.kind);
  return id;
}

void Store::EndSession(std::int64_t session_id, std::int64_t ended_us) {
  std::lock_guard lock(mutex_);
  Transaction transaction(impl_->db, Transaction::Kind::kImmediate);
  impl_->end_session.Reset();
  impl_->end_session.Bind(1, session_id).Bind(2, OrNow(ended_us)).Run();
  if (impl_->db.Changes() != 1) {
    throw std::invalid_argument("session: unknown session id " + std::to_string(session_id));
  }
  transaction.Commit();
}

BatchReport Store::RecordBatch(const std::vector<Sample>& samples) {
  std::lock_guard lock(mutex_);
  Impl& m = *impl_;
  BatchReport report;
  if (samples.empty()) return report;
  std::vector<MeasurementRow> rows;
  rows.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    // Messages are built only on failure: this loop runs for every ingested sample.
    auto what = [i] { return "sample " + std::to_string(i); };
    if (s.seq < 0) throw std::invalid_argument(what() + ".seq: must be >= 0");
    const MeasurementKind kind = m.SessionKind(s.session_id, i);
    if (KindOf(s.data) != kind) {
      throw std::invalid_argument(what() + ": a " + ToString(KindOf(s.data)) +
                                  " measurement for a " + ToString(kind) + " session");
    }
    try {
      ValidateMeasurementFields(s.data);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(what() + "." + e.what());
    }
    rows.push_back(detail::ToRow(s.data));
  }
  report.outcomes.resize(samples.size());
  Transaction transaction(m.db, Transaction::Kind::kImmediate);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Sample& s = samples[i];
    const auto kind_index = static_cast<std::size_t>(KindOf(s.data));
    Statement& insert = *m.insert_sample[kind_index];
    insert.Reset();
    detail::BindRow(insert, s, rows[i]);
    insert.Run();
    if (m.db.Changes() == 1) {
      ++report.stored;
      continue;
    }
    Statement& select = *m.select_sample[kind_index];
    select.Reset();
    select.Bind(1, s.session_id).Bind(2, s.seq);
    if (!select.Step()) throw StorageError(m.db.path() + ": insert ignored but no row found");
    const MeasurementRow stored = detail::ReadRow(select, KindOf(s.data), 1);
    SampleOutcome& outcome = report.outcomes[i];
    // The measurement is the sample's content; when it was taken is not (a file recorded again
    // from a copy carries the copy's time): the same content is a duplicate, its first time kept.
    if (stored == rows[i]) {
      outcome.status = SampleOutcome::Status::kDuplicate;
      ++report.duplicates;
    } else {
      outcome.status = SampleOutcome::Status::kConflict;
      outcome.message = "session " + std::to_string(s.session_id) + " seq " +
                        std::to_string(s.seq) + ": retransmitted with different contents (" +
                        detail::DescribeDifference(KindOf(s.data), stored, rows[i]) + ")";
      ++report.conflicts;
    }
  }
  transaction.Commit();
  return report;
}

}  // namespace colocate::storage
