// The ingest thread: batches made durable together (group commit), then acknowledged.
#include <optional>

#include "idl/wire/wire.hpp"
#include "server/core/calibration_server.hpp"
#include "storage/errors.hpp"
#include "storage/names.hpp"
#include "storage/reader.hpp"

namespace colocate::server {
namespace {

// The device kind a session of `kind` records with (sessions name their device; the server
// registers it on first use).
storage::DeviceKind DeviceKindFor(storage::MeasurementKind kind) {
  switch (kind) {
    case storage::MeasurementKind::kPhantomGrid:
      return storage::DeviceKind::kPhantom;
    case storage::MeasurementKind::kTrackerLink:
    case storage::MeasurementKind::kPivot:
    case storage::MeasurementKind::kTouch:
      return storage::DeviceKind::kTracker;
    case storage::MeasurementKind::kEyeAlignment:
    case storage::MeasurementKind::kWorld:
    case storage::MeasurementKind::kScreen:
      return storage::DeviceKind::kScreen;
    case storage::MeasurementKind::kProjectorGrid:
      return storage::DeviceKind::kProjector;
  }
  return storage::DeviceKind::kTracker;
}

// One batch on its way to an acknowledgement.
struct PendingAck {
  IngestAck ack;
  bool accepted = false;  // header valid and session open
  std::vector<storage::Sample> samples;
  std::vector<SampleRejection> rejections;
};

void Reject(PendingAck& p, StatusCode status, const std::string& message) {
  p.accepted = false;
  p.ack.status(status);
  p.ack.message(wire::TruncateText(message, wire::kMaxWireMessageChars));
}

}  // namespace

void CalibrationServer::IngestLoop() {
  std::optional<storage::Reader> reader;
  for (;;) {
    std::vector<QueuedBatch> batches = batches_.PopUpTo(64);
    if (batches.empty()) return;
    if (!reader) {
      try {
        reader.emplace(options_.db_path);
      } catch (const std::exception& e) {  // acks then go without max_durable_seq
        Log(std::string("ingest reader unavailable: ") + e.what());
      }
    }
    AcknowledgeBatches(reader ? &*reader : nullptr, batches);
  }
}

void CalibrationServer::AcknowledgeBatches(storage::Reader* reader,
                                           std::vector<QueuedBatch>& batches) {
  std::vector<PendingAck> pending(batches.size());
  for (std::size_t b = 0; b < batches.size(); ++b) {
    const MeasurementBatch& batch = batches[b].request;
    PendingAck& p = pending[b];
    p.ack.session(wire::TruncateText(batch.header().session(), wire::kMaxWireNameChars));
    p.ack.max_durable_seq(-1);
    NoteClient(wire::TruncateText(batches[b].context.client_id, wire::kMaxWireNameChars));
    try {
      wire::DecodedBatch decoded = wire::DecodeBatch(batch);
      if (decoded.spec.workbench != options_.workbench) {
        throw wire::WireError("header.workbench", "this server serves workbench '" +
                                                      options_.workbench + "', not '" +
                                                      decoded.spec.workbench + "'");
      }
      // A batch whose every sample is refused leaves no trace: no device, no empty session.
      if (!decoded.samples.empty()) {
        store_.AddDevice(options_.workbench, DeviceKindFor(decoded.spec.kind), decoded.spec.device);
        const std::int64_t session_id = store_.OpenSession(decoded.spec);
        for (const auto& s : decoded.samples) {
          p.samples.push_back({session_id, s.seq, s.recorded_us, s.data});
        }
      }
      for (const auto& [seq, message] : decoded.rejected) {
        SampleRejection r;
        r.seq(seq);
        r.status(STATUS_INVALID_ARGUMENT);
        r.message(wire::TruncateText(message, wire::kMaxWireMessageChars));
        p.rejections.push_back(r);
      }
      p.accepted = true;
    } catch (const std::invalid_argument& e) {  // WireError included
      Reject(p, STATUS_INVALID_ARGUMENT, e.what());
    } catch (const std::exception& e) {
      Reject(p, STATUS_INTERNAL_ERROR, std::string("storage: ") + e.what());
    }
  }

  // Group commit: every accepted batch in one durable transaction; if that is refused, each
  // batch on its own so one bad batch cannot take the others down.
  auto record = [&](std::vector<PendingAck*> group) {
    std::vector<storage::Sample> all;
    for (auto* p : group) all.insert(all.end(), p->samples.begin(), p->samples.end());
    if (all.empty()) return;
    const storage::BatchReport report = store_.RecordBatch(all);
    std::size_t i = 0;
    for (auto* p : group) {
      for (const auto& sample : p->samples) {
        const storage::SampleOutcome& outcome = report.outcomes[i++];
        if (outcome.status == storage::SampleOutcome::Status::kConflict) {
          SampleRejection r;
          r.seq(sample.seq);
          r.status(STATUS_CONFLICT);
          r.message(wire::TruncateText(outcome.message, wire::kMaxWireMessageChars));
          p->rejections.push_back(r);
        } else {
          p->ack.durable_seqs().push_back(sample.seq);
          if (outcome.status == storage::SampleOutcome::Status::kStored) {
            p->ack.stored_count(p->ack.stored_count() + 1);
          } else {
            p->ack.duplicate_count(p->ack.duplicate_count() + 1);
          }
        }
      }
    }
  };
  std::vector<PendingAck*> accepted;
  for (auto& p : pending) {
    if (p.accepted) accepted.push_back(&p);
  }
  try {
    record(accepted);
  } catch (const std::exception&) {
    for (auto* p : accepted) {
      p->ack.durable_seqs().clear();
      p->ack.stored_count(0);
      p->ack.duplicate_count(0);
      try {
        record({p});
      } catch (const std::invalid_argument& e) {
        Reject(*p, STATUS_INVALID_ARGUMENT, e.what());
      } catch (const std::exception& e) {
        Reject(*p, STATUS_INTERNAL_ERROR, std::string("storage: ") + e.what());
      }
    }
  }

  for (std::size_t b = 0; b < batches.size(); ++b) {
    PendingAck& p = pending[b];
    if (p.accepted) {
      try {
        // max(seq) by the primary key: a count over the session per batch made ingest quadratic.
        if (reader) p.ack.max_durable_seq(reader->MaxSeq(p.ack.session()).value_or(-1));
      } catch (const std::exception& e) {
        Log(std::string("max_durable_seq unavailable: ") + e.what());
      }
      p.ack.rejections(p.rejections);
      if (p.rejections.empty()) {
        p.ack.status(STATUS_OK);
      } else {
        const SampleRejection& first = p.rejections.front();
        p.ack.status(first.status());
        p.ack.message(wire::TruncateText(
            std::to_string(p.rejections.size()) + " of " +
                std::to_string(p.rejections.size() + p.ack.durable_seqs().size()) +
                " samples refused; first, seq " + std::to_string(first.seq()) + ": " +
                first.message(),
            wire::kMaxWireMessageChars));
      }
    }
    {
      std::lock_guard<std::mutex> lock(counters_mutex_);
      ++counters_.batches_acknowledged;
      counters_.samples_stored += p.ack.stored_count();
      counters_.samples_duplicate += p.ack.duplicate_count();
      counters_.samples_rejected += p.rejections.size();
    }
    status_dirty_ = true;
    try {
      ingest_service_->SendReply(batches[b].context, p.ack);
    } catch (const std::exception& e) {
      Log(std::string("ingest ack not sent (the client will resend): ") + e.what());
    }
  }
}

}  // namespace colocate::server
