// DecodeBatch: the server's receiver-side guard for MeasurementBatch.
#include <unordered_map>

#include "idl/wire/records.hpp"
#include "storage/names.hpp"

namespace colocate::wire {
namespace {

std::string Element(const char* sequence, std::size_t index) {
  return std::string(sequence) + "[" + std::to_string(index) + "]";
}

// Checks and converts the samples of the batch's one non-empty sequence. Every problem of a
// single sample goes to out.rejected as (seq, "<path>: <reason>"); the first sample with a
// given seq is kept and later ones are rejected.
template <typename WireSampleT>
void DecodeSamples(const std::vector<WireSampleT>& samples, const char* sequence,
                   const std::string& session, DecodedBatch& out) {
  std::unordered_map<std::int64_t, std::size_t> first_index;  // seq -> index of its first use
  first_index.reserve(samples.size());
  out.samples.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const WireSampleT& s = samples[i];
    // Messages are built only for refused samples: ingest runs this for every sample.
    auto reject = [&](const std::string& field, const std::string& reason) {
      out.rejected.emplace_back(s.seq(), Element(sequence, i) + "." + field + ": " + reason);
    };
    if (s.session() != session) {
      reject("session", "differs from header.session (a batch holds one session's samples)");
      continue;
    }
    if (s.seq() < 0) {
      reject("seq", "must be >= 0, got " + std::to_string(s.seq()));
      continue;
    }
    if (s.recorded_us() < 0) {
      reject("recorded_us", "must be >= 0 (microseconds since the Unix epoch), got " +
                                std::to_string(s.recorded_us()));
      continue;
    }
    if (const auto [it, inserted] = first_index.emplace(s.seq(), i); !inserted) {
      reject("seq", std::to_string(s.seq()) + " repeats " + Element(sequence, it->second) +
                        ".seq within the batch");
      continue;
    }
    WireSample decoded;
    decoded.seq = s.seq();
    decoded.recorded_us = s.recorded_us();
    try {
      decoded.data = internal::FromRecord(s.record());
      storage::ValidateMeasurementFields(decoded.data);
    } catch (const std::invalid_argument& e) {
      // WireError from an enum ("eye: unknown value 7") or storage's "psi_rad[4]: ...".
      out.rejected.emplace_back(s.seq(), Element(sequence, i) + ".record." + e.what());
      first_index.erase(s.seq());  // a refused sample does not shadow a later valid one
      continue;
    }
    out.samples.push_back(std::move(decoded));
  }
}

}  // namespace

DecodedBatch DecodeBatch(const MeasurementBatch& batch) {
  CheckName(batch.client_id(), "client_id");
  const SessionHeader& header = batch.header();
  CheckName(header.session(), "header.session");
  const storage::MeasurementKind kind = FromWire(header.kind(), "header.kind");
  CheckName(header.workbench(), "header.workbench");
  CheckName(header.device(), "header.device");
  CheckName(header.user(), "header.user", /*allow_empty=*/true);
  CheckName(header.application(), "header.application", /*allow_empty=*/true);
  CheckName(header.client_id(), "header.client_id", /*allow_empty=*/true);
  if (header.started_us() < 0) {
    throw WireError("header.started_us", "must be >= 0 (microseconds since the Unix epoch), got " +
                                             std::to_string(header.started_us()));
  }

  // Sizes before contents: a hostile batch of a million samples is refused without a scan.
  const auto sizes = internal::SequenceSizes(batch);
  const auto kind_index = static_cast<std::size_t>(kind);
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    if (k != kind_index && sizes[k] != 0) {
      throw WireError(internal::kSequenceNames[k],
                      std::to_string(sizes[k]) + " samples in a batch of kind '" +
                          storage::ToString(kind) + "' (only " +
                          internal::kSequenceNames[kind_index] + " may be non-empty)");
    }
  }
  if (sizes[kind_index] > kMaxBatchSamples) {
    throw WireError(internal::kSequenceNames[kind_index],
                    std::to_string(sizes[kind_index]) + " samples exceed the limit of " +
                        std::to_string(kMaxBatchSamples) + " per batch");
  }

  DecodedBatch out;
  out.spec.name = header.session();
  out.spec.kind = kind;
  out.spec.workbench = header.workbench();
  out.spec.device = header.device();
  if (!header.user().empty()) out.spec.user = header.user();
  if (!header.application().empty()) out.spec.application = header.application();
  out.spec.client = header.client_id().empty() ? batch.client_id() : header.client_id();
  out.spec.started_us = header.started_us();

  const char* sequence = internal::kSequenceNames[kind_index];
  const std::string& session = header.session();
  switch (kind) {
    case storage::MeasurementKind::kPhantomGrid:
      DecodeSamples(batch.phantom_grid_samples(), sequence, session, out);
      break;
    case storage::MeasurementKind::kTrackerLink:
      DecodeSamples(batch.tracker_link_samples(), sequence, session, out);
      break;
    case storage::MeasurementKind::kPivot:
      DecodeSamples(batch.pivot_pose_samples(), sequence, session, out);
      break;
    case storage::MeasurementKind::kTouch:
      DecodeSamples(batch.touch_point_samples(), sequence, session, out);
      break;
    case storage::MeasurementKind::kEyeAlignment:
      DecodeSamples(batch.eye_alignment_samples(), sequence, session, out);
      break;
    case storage::MeasurementKind::kWorld:
      DecodeSamples(batch.world_points_samples(), sequence, session, out);
      break;
    case storage::MeasurementKind::kScreen:
      DecodeSamples(batch.screen_point_samples(), sequence, session, out);
      break;
    case storage::MeasurementKind::kProjectorGrid:
      DecodeSamples(batch.projector_grid_samples(), sequence, session, out);
      break;
  }
  return out;
}

}  // namespace colocate::wire
