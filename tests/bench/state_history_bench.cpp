// What the server's profile publication costs per refresh, as a function of the number of keys
// (user, application pairs) it publishes: writing only the key that changed (what
// server/core/state_publisher.cpp does since dds::TypeSupportOf made a key's instance handle
// depend on the key alone) against clearing the writer's history and rewriting every key (what
// it did before, to drop the superseded samples that unstable handles left behind).
// One StateWriterQos writer on a loopback participant, with and without one matched reader
// (an application subscribed to every key). Median of repetitions is the figure to read.
//   build/tests/bench/state_history_bench --benchmark_repetitions=5
//                                         --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "idl/colocatePubSubTypes.h"
#include "idl/dds/endpoint.hpp"
#include "idl/dds/participant.hpp"
#include "idl/dds/qos.hpp"
#include "idl/dds/topics.hpp"

namespace colocate::dds {
namespace {

// A profile with the content a calibrated user has: two eyes, a head frame, a hotspot, a world
// frame and a dozen result references.
UserProfile Profile(int user, int application, long long revision) {
  UserProfile p;
  p.user("user-" + std::to_string(user));
  p.application(application == 0 ? std::string() : "app-" + std::to_string(application));
  p.workbench("bench-1");
  p.left_eye().present(true);
  p.left_eye().p_receiver_eye_mm({-31.0, -42.0, 24.0});
  p.right_eye().present(true);
  p.right_eye().p_receiver_eye_mm({31.0, -42.0, 24.0});
  p.has_head_frame(true);
  p.X_receiver_head().q_wxyz({1.0, 0.0, 0.0, 0.0});
  p.eye_separation_mm(62.0);
  HotspotMsg hotspot;
  hotspot.tool("stylus");
  hotspot.p_receiver_tip_mm({1.5, -2.0, 148.0});
  p.hotspots().push_back(hotspot);
  p.world_frame().present(true);
  for (int r = 0; r < 12; ++r) {
    ResultRefMsg ref;
    ref.result_id(100 + r);
    p.results().push_back(ref);
  }
  p.applications({"app-1", "app-2"});
  p.revision(revision);
  return p;
}

struct Publisher {
  explicit Publisher(bool with_reader)
      : participant(Options("state-history-bench")),
        writer(participant, kUserProfileTopic, StateWriterQos()) {
    if (with_reader) {
      application = std::make_unique<Participant>(Options("state-history-bench-app"));
      reader = std::make_unique<Reader<UserProfilePubSubType>>(
          *application, kUserProfileTopic, StateReaderQos(),
          [](const UserProfile&, const eprosima::fastdds::dds::SampleInfo&) {});
      writer.WaitForReaders(1, std::chrono::seconds(10));
    }
  }
  static ParticipantOptions Options(const char* name) {
    ParticipantOptions options;
    options.domain_id = 77;
    options.name = name;
    options.partition = "state-history-bench";
    return options;
  }
  Participant participant;
  Writer<UserProfilePubSubType> writer;
  std::unique_ptr<Participant> application;
  std::unique_ptr<Reader<UserProfilePubSubType>> reader;
};

// keys = users * 3 (each user alone and in two applications).
void Publish(benchmark::State& state, bool replace_history, bool with_reader) {
  const int users = static_cast<int>(state.range(0)) / 3;
  Publisher publisher(with_reader);
  std::vector<UserProfile> current;
  for (int u = 0; u < users; ++u) {
    for (int a = 0; a < 3; ++a) current.push_back(Profile(u, a, 1));
  }
  for (const auto& p : current) publisher.writer.Write(p);
  publisher.writer.WaitForAcknowledgments(std::chrono::seconds(30));
  long long revision = 1;
  for (auto _ : state) {
    // One solve changed one user's profile.
    current[0].revision(++revision);
    if (replace_history) {
      std::size_t removed = 0;
      publisher.writer.get()->clear_history(&removed);
      for (const auto& p : current) publisher.writer.Write(p);
    } else {
      publisher.writer.Write(current[0]);
    }
    // A refresh is done when the matched readers have what it wrote.
    publisher.writer.WaitForAcknowledgments(std::chrono::seconds(30));
  }
  state.counters["keys"] = static_cast<double>(current.size());
}

void BM_WriteChangedKeyOnly(benchmark::State& state) { Publish(state, false, false); }
void BM_ReplaceHistory(benchmark::State& state) { Publish(state, true, false); }
void BM_WriteChangedKeyOnly_OneReader(benchmark::State& state) { Publish(state, false, true); }
void BM_ReplaceHistory_OneReader(benchmark::State& state) { Publish(state, true, true); }

BENCHMARK(BM_WriteChangedKeyOnly)->Arg(30)->Arg(300)->Arg(3000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ReplaceHistory)->Arg(30)->Arg(300)->Arg(3000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_WriteChangedKeyOnly_OneReader)
    ->Arg(30)
    ->Arg(300)
    ->Arg(3000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ReplaceHistory_OneReader)->Arg(30)->Arg(300)->Arg(3000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace colocate::dds

BENCHMARK_MAIN();
