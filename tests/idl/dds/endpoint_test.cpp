// Reader<PubSubType>'s listener between two real participants on loopback (the reader's callback
// runs on Fast DDS's receive thread, as it does for a sample from another process): nothing the
// callback throws ends the process (server/README.md "Nothing thrown in a listener ends the
// process"); the sample it threw on is dropped and the next one arrives.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "idl/dds/endpoint.hpp"
#include "idl/dds/participant.hpp"
#include "idl/dds/qos.hpp"
#include "idl/dds/topics.hpp"
#include "tests/idl/dds/dds_test_support.hpp"
#include "tests/idl/dds/sample_values.hpp"

namespace colocate::dds {
namespace {

using namespace std::chrono_literals;

ParticipantOptions TestOptions(int domain) {
  return testing::TestParticipantOptions(domain, "endpoint_test");
}

// Intraprocess delivery would run the reader's callback inside Write on the test's thread; the
// two participants must talk over loopback UDP, so the callback runs on Fast DDS's own thread.
class NoIntraprocess {
 public:
  NoIntraprocess() : saved_(Manager::library_settings()) {
    auto settings = saved_;
    settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
    Manager::library_settings(settings);
  }
  ~NoIntraprocess() { Manager::library_settings(saved_); }

 private:
  using Manager = eprosima::fastrtps::xmlparser::XMLProfileManager;
  eprosima::fastrtps::LibrarySettingsAttributes saved_;
};

// The seqs a callback saw, and a wait for a count.
class Seen {
 public:
  void Add(long long seq) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      seqs_.push_back(seq);
    }
    changed_.notify_all();
  }
  bool WaitFor(std::size_t n, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return seqs_.size() >= n; });
  }
  std::vector<long long> seqs() {
    std::lock_guard<std::mutex> lock(mutex_);
    return seqs_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<long long> seqs_;
};

// Writes samples seq 0, 1, 2 (reliable, in order) to a reader whose callback throws `thrown`
// on seq 0; the process must live and seqs 1 and 2 must reach the callback.
template <class Thrown>
void ExpectTheNextSamplesArriveAfterTheCallbackThrew(const Thrown& thrown) {
  NoIntraprocess no_intraprocess;
  const int domain = testing::TestDomainId();
  Participant writer_side(TestOptions(domain));
  Participant reader_side(TestOptions(domain));
  Seen seen;
  Reader<PhantomGridSamplePubSubType> reader(reader_side, "test/Throwing", MeasurementReaderQos(),
                                             [&](const PhantomGridSample& s, const auto&) {
                                               seen.Add(s.seq());
                                               if (s.seq() == 0) throw thrown;
                                             });
  Writer<PhantomGridSamplePubSubType> writer(writer_side, "test/Throwing", MeasurementWriterQos());
  ASSERT_TRUE(writer.WaitForReaders(1, 5s));
  ASSERT_TRUE(reader.WaitForWriters(1, 5s));
  testing::Values values;
  PhantomGridSample sample = testing::MakePhantomGridSample(values);
  for (long long seq = 0; seq < 3; ++seq) {
    sample.seq(seq);
    writer.Write(sample);
  }
  ASSERT_TRUE(seen.WaitFor(3, 8s)) << "got " << seen.seqs().size() << " of 3 samples";
  EXPECT_EQ(seen.seqs(), (std::vector<long long>{0, 1, 2}))
      << "every sample once, in order, the one the callback threw on included";
}

TEST(ReaderListenerTest, ACallbackThrowingRuntimeErrorLosesThatSampleAlone) {
  ExpectTheNextSamplesArriveAfterTheCallbackThrew(std::runtime_error("a handler failed"));
}

TEST(ReaderListenerTest, ACallbackThrowingBadAllocLosesThatSampleAlone) {
  ExpectTheNextSamplesArriveAfterTheCallbackThrew(std::bad_alloc());
}

}  // namespace
}  // namespace colocate::dds
