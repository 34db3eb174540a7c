// Writes the seed corpus of wire_messages_fuzz into the directory argv[1]: one well-formed
// message of each type it decodes (its selector byte first, then its CDR payload; the solve
// request with options of every kind of value), so fuzzing starts from messages the checks
// accept rather than from bytes Fast CDR refuses.
#include <cstdio>
#include <fstream>
#include <string>

#include "idl/dds/topics.hpp"

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

template <class PubSub>
bool Write(const std::string& path, char selector, typename PubSub::type sample) {
  PubSub type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)() + 64);
  if (!type.serialize(&sample, &payload)) return false;
  std::ofstream out(path, std::ios::binary);
  out.put(selector);
  out.write(reinterpret_cast<const char*>(payload.data), payload.length);
  return static_cast<bool>(out);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: wire_seeds DIR\n");
    return 2;
  }
  using namespace colocate;
  const std::string dir = argv[1];
  MeasurementBatch batch;
  batch.request_id(1);
  batch.client_id("fuzz-client");
  batch.header().session("session-1");
  batch.header().kind(MEASUREMENT_PHANTOM_GRID);
  batch.header().workbench("bench");
  batch.header().device("phantom");
  batch.header().client_id("fuzz-client");
  PhantomGridSample sample;
  sample.session("session-1");
  sample.seq(0);
  sample.recorded_us(1);
  batch.phantom_grid_samples().push_back(sample);
  HistoryRequest history;
  history.request_id(2);
  history.client_id("fuzz-client");
  history.user("alice");
  history.limit(10);
  RollbackRequest rollback;
  rollback.request_id(3);
  rollback.client_id("fuzz-client");
  rollback.workbench("bench");
  rollback.device("phantom");
  ResultGetReply reply;
  reply.request_id(4);
  reply.client_id("fuzz-client");
  SolveRequest solve;
  solve.request_id(5);
  solve.client_id("fuzz-client");
  solve.kind(RESULT_TRACKER);
  solve.sessions().push_back("session-1");
  solve.workbench("bench");
  solve.options_json(
      R"({"spacing_mm": 20, "smoothing": 0.5, "holdout_every": 4, "tool": "stylus", )"
      R"("left_handed": false, "p_origin_mm": [1, 2, 3], "margin_mm": null, )"
      R"("noise": {"marker_mm": 0.5, "tracker_orientation_deg": 0.1}})");
  ActivateRequest activate;
  activate.request_id(6);
  activate.client_id("fuzz-client");
  activate.result_id(7);
  activate.actor("alice");
  activate.reason("better");
  activate.server_workbench("bench");
  UserProfile profile;
  profile.user("alice");
  profile.workbench("bench");
  profile.X_receiver_head().q_wxyz({1, 0, 0, 0});
  profile.applications().push_back("sculpt");
  profile.revision(1);
  DeviceState device;
  device.workbench("bench");
  device.revision(1);
  device.tracker_correction().present(true);
  device.tracker_correction().spacing_mm(10);
  device.tracker_correction().dims({2, 2, 2});
  device.tracker_correction().nodes().resize(8);
  device.tracker_correction().range_error_exponent(1);
  const bool ok = Write<dds::IngestService::RequestType>(dir + "/batch", 0, batch) &&
                  Write<dds::SolveService::RequestType>(dir + "/solve", 4, solve) &&
                  Write<dds::ActivateService::RequestType>(dir + "/activate", 5, activate) &&
                  Write<dds::UserProfileType>(dir + "/profile", 6, profile) &&
                  Write<dds::DeviceStateType>(dir + "/device_state", 7, device) &&
                  Write<dds::HistoryService::RequestType>(dir + "/history", 1, history) &&
                  Write<dds::RollbackService::RequestType>(dir + "/rollback", 2, rollback) &&
                  Write<dds::ResultGetService::ReplyType>(dir + "/result_get", 3, reply);
  if (!ok) std::fprintf(stderr, "wire_seeds: could not write the seeds into %s\n", dir.c_str());
  return ok ? 0 : 1;
}
