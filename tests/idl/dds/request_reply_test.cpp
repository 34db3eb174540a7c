// Request/reply by hand: a Solve server in this process answers two client processes that call
// it at the same time; each client gets exactly its own replies (content filter on client_id,
// related sample identity), the server replies from a worker thread as the real server will.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "idl/dds/request_reply.hpp"
#include "tests/idl/dds/dds_test_support.hpp"
#include "tests/idl/dds/pki_test_support.hpp"

namespace colocate::dds {
namespace {

using namespace std::chrono_literals;

ParticipantOptions TestOptions(int domain) {
  return testing::TestParticipantOptions(domain, "request_reply_test");
}

// A Solve server whose handler only queues; a worker thread replies "solved <session>".
class EchoSolveServer {
 public:
  explicit EchoSolveServer(Participant& participant)
      : server_(participant, [this](const SolveRequest& r, const RequestContext& c) {
          std::lock_guard<std::mutex> lock(mutex_);
          queue_.emplace_back(r, c);
          ++requests_by_client_[c.client_id];
          wake_.notify_one();
        }) {
    worker_ = std::thread([this] { Work(); });
  }
  ~EchoSolveServer() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    worker_.join();
  }
  std::map<std::string, int> requests_by_client() {
    std::lock_guard<std::mutex> lock(mutex_);
    return requests_by_client_;
  }
  int write_failures() const { return write_failures_; }

 private:
  void Work() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      auto [request, context] = queue_.front();
      queue_.pop_front();
      lock.unlock();
      SolveReply reply;
      reply.status(STATUS_OK);
      reply.message("solved " +
                    (request.sessions().empty() ? std::string("?") : request.sessions().front()));
      try {
        server_.SendReply(context, reply);
      } catch (const WriteError&) {
        ++write_failures_;
      }
      lock.lock();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::pair<SolveRequest, RequestContext>> queue_;
  std::map<std::string, int> requests_by_client_;
  std::atomic<int> write_failures_{0};
  bool stop_ = false;
  ServiceServer<SolveService> server_;
  std::thread worker_;
};

TEST(RequestReply, TwoConcurrentClientProcessesEachGetOnlyTheirOwnReplies) {
  const int domain = testing::TestDomainId();
  Participant participant(TestOptions(domain));
  EchoSolveServer server(participant);
  constexpr int kCalls = 40;
  testing::ChildProcess alice({COLOCATE_DDS_PEER, "solve-client", std::to_string(domain),
                               testing::TestPartition(), "alice", std::to_string(kCalls)});
  testing::ChildProcess bob({COLOCATE_DDS_PEER, "solve-client", std::to_string(domain),
                             testing::TestPartition(), "bob", std::to_string(kCalls)});
  std::string alice_line, bob_line;
  ASSERT_TRUE(alice.ReadLine(&alice_line, 9s)) << "alice never reported";
  ASSERT_TRUE(bob.ReadLine(&bob_line, 9s)) << "bob never reported";
  // "foreign 0": not one reply for the other client got past the content filter.
  EXPECT_EQ(alice_line, "ok " + std::to_string(kCalls) + " foreign 0");
  EXPECT_EQ(bob_line, "ok " + std::to_string(kCalls) + " foreign 0");
  EXPECT_EQ(alice.WaitExit(5s), 0);
  EXPECT_EQ(bob.WaitExit(5s), 0);

  const auto by_client = server.requests_by_client();
  ASSERT_EQ(by_client.size(), 2u) << "two client ids";
  for (const auto& [client, count] : by_client) {
    EXPECT_EQ(count, kCalls) << client << ": every request reached the server once";
    EXPECT_TRUE(client.rfind("alice-", 0) == 0 || client.rfind("bob-", 0) == 0) << client;
  }
  EXPECT_EQ(server.write_failures(), 0);
}

TEST(RequestReply, RepliesAreCorrelatedByRequestInOneProcess) {
  const int domain = testing::TestDomainId();
  Participant participant(TestOptions(domain));
  EchoSolveServer server(participant);
  ServiceClient<SolveService> client(participant, MakeClientId("inproc"));
  ASSERT_TRUE(client.WaitForServer(5s));
  // Several requests in flight at once; each Wait gets the reply of its own request.
  std::vector<std::uint64_t> ids;
  for (int k = 0; k < 5; ++k) {
    SolveRequest request;
    request.sessions().push_back("s" + std::to_string(k));
    ids.push_back(client.Send(request));
  }
  for (int k = 4; k >= 0; --k) {
    const auto reply = client.Wait(ids[static_cast<std::size_t>(k)], 3s);
    ASSERT_TRUE(reply.has_value()) << "request " << k;
    EXPECT_EQ(reply->message(), "solved s" + std::to_string(k));
    EXPECT_EQ(reply->request_id(), ids[static_cast<std::size_t>(k)]);
    EXPECT_EQ(reply->client_id(), client.client_id());
  }
}

// The Ingest service with the measurement QoS class on its request: batches of samples go out,
// acknowledgements listing each batch's sequence numbers come back.
TEST(RequestReply, IngestBatchesAreAcknowledgedSampleBySample) {
  const int domain = testing::TestDomainId();
  Participant server_side(TestOptions(domain));
  Participant client_side(TestOptions(domain));
  std::unique_ptr<ServiceServer<IngestService>> server;
  std::atomic<int> batches{0};
  server = std::make_unique<ServiceServer<IngestService>>(
      server_side,
      [&](const MeasurementBatch& batch, const RequestContext& context) {
        ++batches;
        IngestAck ack;
        ack.session(batch.header().session());
        ack.status(STATUS_OK);
        for (const auto& sample : batch.pivot_pose_samples()) {
          ack.durable_seqs().push_back(sample.seq());
        }
        ack.stored_count(static_cast<std::uint32_t>(ack.durable_seqs().size()));
        server->SendReply(context, ack);
      },
      MeasurementReaderQos(), ReplyWriterQos());
  ServiceClient<IngestService> client(client_side, MakeClientId("recorder"), MeasurementWriterQos(),
                                      ReplyReaderQos());
  ASSERT_TRUE(client.WaitForServer(5s));
  std::int64_t next_seq = 0;
  for (int b = 0; b < 20; ++b) {
    MeasurementBatch batch;
    batch.header().session("pivot-session");
    batch.header().kind(MEASUREMENT_PIVOT);
    std::vector<std::int64_t> sent;
    for (int i = 0; i < 10; ++i) {
      PivotPoseSample sample;
      sample.session("pivot-session");
      sample.seq(next_seq);
      sent.push_back(next_seq++);
      batch.pivot_pose_samples().push_back(sample);
    }
    const auto ack = client.Call(batch, 3s);
    ASSERT_TRUE(ack.has_value()) << "batch " << b;
    EXPECT_EQ(ack->durable_seqs(), sent) << "batch " << b;
    EXPECT_EQ(ack->session(), "pivot-session");
  }
  EXPECT_EQ(batches.load(), 20);
}

TEST(RequestReply, CallWithoutServerTimesOut) {
  Participant participant(TestOptions(testing::TestDomainId()));
  ServiceClient<SolveService> client(participant, MakeClientId("lonely"));
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(client.Call(SolveRequest(), 300ms).has_value());
  EXPECT_LT(std::chrono::steady_clock::now() - start, 3s) << "the timeout bounds the call";
}

TEST(RequestReply, ClientIdsThatCouldBreakTheFilterAreRefused) {
  Participant participant(TestOptions(testing::TestDomainId()));
  for (const std::string& bad :
       std::vector<std::string>{"", "a'b", "with space", std::string(65, 'x')}) {
    EXPECT_THROW(ServiceClient<SolveService>(participant, bad), std::invalid_argument) << bad;
  }
  EXPECT_NO_THROW(ValidateClientId(MakeClientId("ok_client.1")));
}

// Request ids are random, not a counter another participant could predict; an explicit id
// (a resend after the client restarted) is kept.
TEST(RequestReply, RequestIdsAreRandomAndAnExplicitIdIsKept) {
  Participant participant(TestOptions(testing::TestDomainId()));
  ServiceClient<SolveService> a(participant, "ids-a");
  ServiceClient<SolveService> b(participant, "ids-b");
  std::set<std::uint64_t> ids;
  std::uint64_t previous = 0;
  int consecutive = 0;
  for (int i = 0; i < 20; ++i) {
    const std::uint64_t id = a.Send(SolveRequest());
    EXPECT_GT(id, 0u);
    EXPECT_LE(id, static_cast<std::uint64_t>(INT64_MAX));  // what the server can record
    consecutive += id == previous + 1 ? 1 : 0;
    previous = id;
    ids.insert(id);
  }
  ids.insert(b.Send(SolveRequest()));
  EXPECT_EQ(ids.size(), 21u);
  EXPECT_EQ(consecutive, 0);
  EXPECT_GT(*ids.rbegin(), std::uint64_t{1} << 40);  // not a small counter
  EXPECT_EQ(a.Send(SolveRequest(), 4242), 4242u);
}

// With DDS-Security a client takes a reply only from a server identity (OU=server), by the
// verified subject of the writer's participant (SampleInfo::publication_handle's GUID prefix),
// never by the payload. An identity of the same CA whose permissions were issued to write the
// reply topic (a recorder, mallory, its grant edited and re-signed with the CA key) forges an
// ack of 5300 stored samples for a real, pending ingest request (its client id, request id and
// related sample identity), as the fake acks did: the client drops it, says so once,
// and takes the real server's ack.
TEST(RequestReply, WithSecurityOnlyAServerIdentitysReplyIsAccepted) {
  const testing::TempPki pki("rr-sec", "server:server recorder:recorder mallory:recorder");
  ASSERT_TRUE(pki.ok());
  ASSERT_TRUE(pki.GrantRecorderPublish("mallory", {"rr/IngestReply"}));
  const int domain = testing::TestDomainId();
  const auto options = [&](const std::string& name) {
    ParticipantOptions o = testing::TestParticipantOptions(domain, name);
    o.security_identity_dir = pki.Dir(name);
    return o;
  };
  Participant server_participant(options("server"));
  Participant client_participant(options("recorder"));
  Participant mallory(options("mallory"));
  std::mutex mutex;
  std::condition_variable arrived;
  std::optional<RequestContext> request;
  ServiceServer<IngestService> server(server_participant,
                                      [&](const MeasurementBatch&, const RequestContext& c) {
                                        std::lock_guard<std::mutex> lock(mutex);
                                        request = c;
                                        arrived.notify_all();
                                      });
  {
    ServiceClient<IngestService> client(client_participant, MakeClientId("victim"));
    Writer<IngestService::ReplyType> forger(mallory, ReplyTopicName<IngestService>(),
                                            ReplyWriterQos());
    ASSERT_TRUE(client.WaitForServer(20s));
    ASSERT_TRUE(forger.WaitForReaders(1, 20s));  // the client's reply reader
    MeasurementBatch batch;
    batch.header().session("s");
    batch.header().workbench("bench-1");
    const std::uint64_t id = client.Send(batch);
    {
      std::unique_lock<std::mutex> lock(mutex);
      ASSERT_TRUE(arrived.wait_for(lock, 10s, [&] { return request.has_value(); }));
    }
    IngestAck forged;
    forged.client_id(client.client_id());
    forged.request_id(id);
    forged.session("s");
    forged.status(STATUS_OK);
    forged.message("forged");
    forged.stored_count(5300);
    eprosima::fastrtps::rtps::WriteParams params;
    params.related_sample_identity(request->identity);
    ::testing::internal::CaptureStderr();
    forger.Write(forged, params);
    ASSERT_TRUE(forger.WaitForAcknowledgments(10s));
    for (int i = 0; i < 100 && client.non_server_replies() == 0; ++i)
      std::this_thread::sleep_for(20ms);
    EXPECT_EQ(client.non_server_replies(), 1u);
    IngestAck real;
    real.session("s");
    real.status(STATUS_OK);
    real.message("real");
    server.SendReply(*request, real);
    const std::optional<IngestAck> reply = client.Wait(id, 10s);
    ASSERT_TRUE(reply.has_value());
    EXPECT_EQ(reply->message(), "real");
    EXPECT_EQ(reply->stored_count(), 0u);
    // Again: dropped and counted, not reported a second time.
    forger.Write(forged, params);
    ASSERT_TRUE(forger.WaitForAcknowledgments(10s));
    for (int i = 0; i < 100 && client.non_server_replies() < 2; ++i)
      std::this_thread::sleep_for(20ms);
    EXPECT_EQ(client.non_server_replies(), 2u);
    const std::string log = ::testing::internal::GetCapturedStderr();
    const std::string said =
        "a 'rr/IngestReply' reply for client '" + client.client_id() +
        "' from 'CN=mallory,OU=recorder,O=Colocate', which is not a server identity (OU=server), "
        "was dropped (reported once)";
    EXPECT_NE(log.find(said), std::string::npos) << log;
    EXPECT_EQ(log.find(said, log.find(said) + 1), std::string::npos) << log;
  }
}

}  // namespace
}  // namespace colocate::dds
