#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <string>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "idl/dds/participant.hpp"
#include "idl/dds/type_support.hpp"

namespace colocate::dds {

// Counts matched remote endpoints and lets a thread wait for a count. Thread-safe.
class MatchCounter {
 public:
  void Update(int current_count) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      count_ = current_count;
    }
    changed_.notify_all();
  }
  int count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return count_;
  }
  // True when at least `n` endpoints are matched before the timeout.
  bool WaitFor(int n, std::chrono::milliseconds timeout) const {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return count_ >= n; });
  }

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  int count_ = 0;
};

// Raised when DataWriter::write refuses a sample (history full after max_blocking_time, or a
// deleted entity). The sample was NOT sent.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A typed DataWriter on one topic of a Participant. Deleted (listener detached first) before
// the participant. PubSubType is a fastddsgen-generated <Type>PubSubType.
template <class PubSubType>
class Writer : private eprosima::fastdds::dds::DataWriterListener {
 public:
  using Sample = typename PubSubType::type;

  Writer(Participant& participant, const std::string& topic_name,
         const eprosima::fastdds::dds::DataWriterQos& qos)
      : participant_(participant), topic_name_(topic_name) {
    auto* topic = participant.GetTopic(topic_name, TypeSupportOf<PubSubType>());
    writer_ = participant.publisher()->create_datawriter(
        topic, qos, this, eprosima::fastdds::dds::StatusMask::publication_matched());
    if (writer_ == nullptr) {
      throw std::runtime_error("Fast DDS could not create a writer on '" + topic_name + "'" +
                               (participant.secured()
                                    ? " (DDS-Security: the permissions of identity '" +
                                          participant.security_identity_dir() +
                                          "' do not allow publishing it)"
                                    : std::string()));
    }
  }
  ~Writer() override {
    writer_->set_listener(nullptr);
    participant_.publisher()->delete_datawriter(writer_);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Writes one sample; throws WriteError naming the topic and Fast DDS's return code.
  void Write(const Sample& sample) {
    const auto rc = writer_->write(const_cast<Sample*>(&sample),
                                   eprosima::fastrtps::rtps::c_InstanceHandle_Unknown);
    if (rc != ReturnCode_t::RETCODE_OK) {
      throw WriteError("write on '" + topic_name_ + "' failed with Fast DDS return code " +
                       std::to_string(rc()));
    }
  }
  // Writes with parameters (e.g. related_sample_identity); params.sample_identity() is the
  // written sample's identity afterwards. Throws WriteError.
  void Write(const Sample& sample, eprosima::fastrtps::rtps::WriteParams& params) {
    if (!writer_->write(const_cast<Sample*>(&sample), params)) {
      throw WriteError("write on '" + topic_name_ + "' failed (history full or writer gone)");
    }
  }

  int matched_readers() const { return matched_.count(); }
  bool WaitForReaders(int n, std::chrono::milliseconds timeout) const {
    return matched_.WaitFor(n, timeout);
  }
  // Waits until every matched reader acknowledged every sample (reliable writers).
  bool WaitForAcknowledgments(std::chrono::milliseconds timeout) {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count();
    return writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
               static_cast<std::int32_t>(ns / 1'000'000'000),
               static_cast<std::uint32_t>(ns % 1'000'000'000))) == ReturnCode_t::RETCODE_OK;
  }
  eprosima::fastdds::dds::DataWriter* get() const { return writer_; }

 private:
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& s) override {
    matched_.Update(s.current_count);
  }

  Participant& participant_;
  std::string topic_name_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  MatchCounter matched_;
};

// A typed DataReader calling `on_sample` for every valid sample, on a Fast DDS thread (keep it
// short: hand work to another thread). Deleted (listener detached first) before the
// participant.
template <class PubSubType>
class Reader : private eprosima::fastdds::dds::DataReaderListener {
 public:
  using Sample = typename PubSubType::type;
  using Callback = std::function<void(const Sample&, const eprosima::fastdds::dds::SampleInfo&)>;

  // On topic `topic_name`.
  Reader(Participant& participant, const std::string& topic_name,
         const eprosima::fastdds::dds::DataReaderQos& qos, Callback on_sample)
      : Reader(participant, participant.GetTopic(topic_name, TypeSupportOf<PubSubType>()), qos,
               std::move(on_sample)) {}
  // On any topic description, e.g. a ContentFilteredTopic from Participant::GetFilteredTopic.
  Reader(Participant& participant, eprosima::fastdds::dds::TopicDescription* topic,
         const eprosima::fastdds::dds::DataReaderQos& qos, Callback on_sample)
      : participant_(participant), on_sample_(std::move(on_sample)) {
    using eprosima::fastdds::dds::StatusMask;
    reader_ = participant.subscriber()->create_datareader(
        topic, qos, this, StatusMask::data_available() << StatusMask::subscription_matched());
    if (reader_ == nullptr) {
      throw std::runtime_error("Fast DDS could not create a reader on '" + topic->get_name() + "'" +
                               (participant.secured()
                                    ? " (DDS-Security: the permissions of identity '" +
                                          participant.security_identity_dir() +
                                          "' do not allow subscribing to it)"
                                    : std::string()));
    }
  }
  ~Reader() override {
    reader_->set_listener(nullptr);
    participant_.subscriber()->delete_datareader(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  int matched_writers() const { return matched_.count(); }
  bool WaitForWriters(int n, std::chrono::milliseconds timeout) const {
    return matched_.WaitFor(n, timeout);
  }
  eprosima::fastdds::dds::DataReader* get() const { return reader_; }

 private:
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    // Nothing thrown may unwind into Fast DDS's thread (std::terminate): not by the callback,
    // nor by take_next_sample's deserialisation (std::bad_alloc for an absurd length field).
    // A failed take is skipped and taking goes on (samples behind it would otherwise wait for
    // the next arrival), a bounded number of times in a row in case the same one keeps failing.
    int failures = 0;
    while (failures < 16) {
      Sample sample;
      eprosima::fastdds::dds::SampleInfo info;
      try {
        if (reader->take_next_sample(&sample, &info) != ReturnCode_t::RETCODE_OK) break;
      } catch (const std::exception& e) {
        ++failures;
        std::cerr << "colocate: taking a '" << reader->get_topicdescription()->get_name()
                  << "' sample failed: " << e.what() << std::endl;
        continue;
      }
      failures = 0;
      if (!info.valid_data) continue;
      try {
        on_sample_(sample, info);
      } catch (const std::exception& e) {
        std::cerr << "colocate: a '" << reader->get_topicdescription()->get_name()
                  << "' sample was dropped: " << e.what() << std::endl;
      }
    }
  }
  void on_subscription_matched(
      eprosima::fastdds::dds::DataReader*,
      const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
    matched_.Update(s.current_count);
  }

  Participant& participant_;
  Callback on_sample_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  MatchCounter matched_;
};

}  // namespace colocate::dds
