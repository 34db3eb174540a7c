#include "clients/lib/recorder.hpp"

#include <algorithm>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "clients/lib/status_names.hpp"
#include "idl/dds/qos.hpp"

namespace colocate::client {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

std::int64_t NowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

milliseconds Left(Clock::time_point deadline) {
  return std::max(milliseconds(0),
                  std::chrono::duration_cast<milliseconds>(deadline - Clock::now()));
}

}  // namespace

std::string RecordReport::ToString() const {
  std::ostringstream out;
  out << samples << " samples: " << durable << " durable (" << stored << " newly stored, "
      << duplicates << " already stored), " << rejected.size() << " rejected, " << unacknowledged
      << " not acknowledged; " << batches_sent << " batches sent (" << resends
      << " resent); session max durable seq " << max_durable_seq << "\n";
  for (const auto& r : rejected) {
    out << "  rejected seq " << r.seq << " (" << StatusName(r.status) << "): " << r.message << "\n";
  }
  if (!error.empty()) out << "  stopped: " << error << "\n";
  return out.str();
}

Recorder::Recorder(Connection& connection, const RecorderOptions& options)
    : connection_(connection),
      options_(options),
      ingest_(connection.participant(), connection.client_id(), dds::MeasurementWriterQos()) {
  if (options.batch_size < 1 || options.batch_size > wire::kMaxBatchSamples) {
    throw std::invalid_argument("batch_size must be 1.." + std::to_string(wire::kMaxBatchSamples) +
                                ", got " + std::to_string(options.batch_size));
  }
  if (options.ack_timeout.count() <= 0 || options.server_timeout.count() <= 0 ||
      options.retry_delay.count() < 0) {
    throw std::invalid_argument("ack_timeout and server_timeout must be > 0, retry_delay >= 0");
  }
}

SessionHeader Recorder::MakeHeader(const RecordSession& session) const {
  wire::CheckName(session.session, "session");
  wire::CheckName(session.workbench, "workbench");
  wire::CheckName(session.device, "device");
  wire::CheckName(session.user, "user", /*allow_empty=*/true);
  wire::CheckName(session.application, "application", /*allow_empty=*/true);
  wire::CheckName(session.client, "client");
  SessionHeader header;
  header.session(session.session);
  header.kind(wire::ToWire(session.kind));
  header.workbench(session.workbench);
  header.device(session.device);
  header.user(session.user);
  header.application(session.application);
  header.client_id(session.client);
  header.started_us(session.started_us != 0 ? session.started_us : NowUs());
  return header;
}

MeasurementBatch Recorder::MakeBatch(const SessionHeader& header) const {
  MeasurementBatch batch;
  batch.header(header);
  return batch;
}

std::int64_t Recorder::MaxDurableSeq(const RecordSession& session) {
  const SessionHeader header = MakeHeader(session);
  const auto deadline = Clock::now() + options_.server_timeout;
  bool matched = false;
  while (Clock::now() < deadline) {
    if (!ingest_.WaitForServer(Left(deadline))) break;
    matched = true;
    const auto id = ingest_.Send(MakeBatch(header));
    const auto ack = ingest_.Wait(id, std::min(options_.ack_timeout, Left(deadline)));
    if (!ack) continue;
    if (ack->status() == STATUS_BUSY) {
      std::this_thread::sleep_for(options_.retry_delay);
      continue;
    }
    if (ack->status() != STATUS_OK) {
      throw std::runtime_error(std::string("the server refused session '") + session.session +
                               "' (" + StatusName(ack->status()) + "): " + ack->message());
    }
    return ack->max_durable_seq();
  }
  if (!matched) throw NoServerError(connection_.domain_id(), options_.server_timeout);
  throw RequestTimeoutError("the Colocate server on domain " +
                            std::to_string(connection_.domain_id()) + " serving workbench '" +
                            session.workbench + "' did not acknowledge within " +
                            FormatSeconds(options_.server_timeout) +
                            " s (a server of another workbench does not answer: is the workbench "
                            "right?)");
}

RecordReport Recorder::Record(const RecordSession& session,
                              const std::vector<wire::WireSample>& samples) {
  RecordSession fixed = session;
  if (fixed.started_us == 0) fixed.started_us = NowUs();
  const SessionHeader header = MakeHeader(fixed);

  // Pending samples by seq: the ones not yet acknowledged durable or rejected.
  std::map<std::int64_t, const wire::WireSample*> pending;
  for (const auto& s : samples) {
    if (storage::KindOf(s.data) != session.kind) {
      throw std::invalid_argument("sample seq " + std::to_string(s.seq) +
                                  " is not of the session's kind");
    }
    if (s.seq < 0) throw std::invalid_argument("sample seq " + std::to_string(s.seq) + " < 0");
    if (!pending.emplace(s.seq, &s).second) {
      throw std::invalid_argument("sample seq " + std::to_string(s.seq) + " appears twice");
    }
  }

  RecordReport report;
  report.samples = samples.size();
  bool ever_answered = false;
  bool ever_matched = false;
  auto last_progress = Clock::now();
  milliseconds busy_delay = options_.retry_delay;
  int acks_without_progress = 0;
  std::string last_refusal;  // the last BUSY / INTERNAL_ERROR answer, for the report

  // An empty recording still opens the session and reports where it stands.
  bool need_round = true;
  while (need_round || !pending.empty()) {
    need_round = false;
    const auto deadline = last_progress + options_.server_timeout;
    if (Clock::now() >= deadline) {
      if (!ever_answered && !ever_matched) {
        throw NoServerError(connection_.domain_id(), options_.server_timeout);
      }
      report.error = last_refusal.empty()
                         ? "no Colocate server acknowledged on domain " +
                               std::to_string(connection_.domain_id()) + " within " +
                               FormatSeconds(options_.server_timeout) + " s"
                         : "the server kept answering " + last_refusal + " for " +
                               FormatSeconds(options_.server_timeout) + " s";
      break;
    }
    if (!ingest_.WaitForServer(Left(deadline))) {
      need_round = pending.empty() && !ever_answered;
      continue;
    }
    ever_matched = true;

    MeasurementBatch batch = MakeBatch(header);
    std::vector<std::int64_t> in_batch;
    for (const auto& [seq, sample] : pending) {
      if (in_batch.size() == options_.batch_size) break;
      wire::AppendSample(batch, *sample);
      in_batch.push_back(seq);
    }
    const auto id = ingest_.Send(std::move(batch));
    ++report.batches_sent;
    const auto ack = ingest_.Wait(id, std::min(options_.ack_timeout, Left(deadline)));
    if (!ack) {  // lost, or the server restarted: send again (it stores each seq once)
      ++report.resends;
      need_round = pending.empty() && !ever_answered;
      continue;
    }
    ever_answered = true;
    if (ack->status() == STATUS_BUSY || ack->status() == STATUS_INTERNAL_ERROR) {
      last_refusal = std::string(StatusName(ack->status())) + " (" + ack->message() + ")";
      ++report.resends;
      std::this_thread::sleep_for(busy_delay);
      busy_delay = std::min(busy_delay * 2, milliseconds(2000));
      continue;
    }
    busy_delay = options_.retry_delay;
    last_refusal.clear();
    if (ack->status() != STATUS_OK) {
      report.error = std::string("the server refused the batch (") + StatusName(ack->status()) +
                     "): " + ack->message();
      break;
    }
    if (ack->session() != session.session) {
      report.error = "the server acknowledged session '" + ack->session() + "' instead of '" +
                     session.session + "'";
      break;
    }
    std::size_t progress = 0;
    for (const auto seq : ack->durable_seqs()) {
      if (pending.erase(seq) > 0) {
        ++report.durable;
        ++progress;
      }
    }
    for (const auto& r : ack->rejections()) {
      if (pending.erase(r.seq()) > 0) {
        report.rejected.push_back({r.seq(), r.status(), r.message()});
        ++progress;
      }
    }
    report.stored += ack->stored_count();
    report.duplicates += ack->duplicate_count();
    report.max_durable_seq = ack->max_durable_seq();
    if (progress > 0 || in_batch.empty()) {
      last_progress = Clock::now();
      acks_without_progress = 0;
    } else if (++acks_without_progress >= 3) {
      report.error = "the server acknowledged a batch three times without accounting for seq " +
                     std::to_string(in_batch.front());
      break;
    }
  }
  report.unacknowledged = pending.size();
  std::sort(report.rejected.begin(), report.rejected.end(),
            [](const RejectedSample& a, const RejectedSample& b) { return a.seq < b.seq; });
  return report;
}

}  // namespace colocate::client
