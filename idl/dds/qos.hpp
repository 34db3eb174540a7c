#pragma once

#include <cstdint>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

// The three QoS classes of Colocate's topics (issue 6). Every class uses dynamic payload memory
// (DYNAMIC_REUSABLE): fastddsgen sizes bounded sequences at their bound, and preallocating a
// measurement batch or a correction table per history slot would cost megabytes per endpoint.
namespace colocate::dds {

// State topics (user profiles, device state, server status): RELIABLE, TRANSIENT_LOCAL,
// KEEP_LAST 1 per key, so a late-joining reader gets the current value of every key at once.
// max_instances bounds the keys a writer keeps (default 100,000 profile keys: users +
// applications + the pairs with results of their own; 10,000 users and 100 applications with
// every tenth pair calibrated take 20,100).
// Writers heartbeat every heartbeat_period_ms (default 100): a late joiner whose reader was not
// yet matched when the writer first sent it the history gets it at the next heartbeat, not
// after Fast DDS's default 3 s.
struct StateQosOptions {
  std::int32_t max_instances = 100'000;
  std::uint32_t heartbeat_period_ms = 100;
};
eprosima::fastdds::dds::DataWriterQos StateWriterQos(const StateQosOptions& options = {});
eprosima::fastdds::dds::DataReaderQos StateReaderQos(const StateQosOptions& options = {});

// Measurement topics (the Ingest request): RELIABLE, KEEP_ALL with at most max_samples
// unacknowledged samples; heartbeats every heartbeat_period_ms so acknowledged samples free the
// history quickly. write() blocks up to max_blocking_time_ms when the history is full and then
// fails: callers must check it (Writer::Write does) and resend later.
struct MeasurementQosOptions {
  std::int32_t max_samples = 256;
  std::uint32_t heartbeat_period_ms = 50;
  std::uint32_t max_blocking_time_ms = 1000;
};
eprosima::fastdds::dds::DataWriterQos MeasurementWriterQos(
    const MeasurementQosOptions& options = {});
eprosima::fastdds::dds::DataReaderQos MeasurementReaderQos(
    const MeasurementQosOptions& options = {});

// Request/reply topics: RELIABLE. Requests are VOLATILE (a restarted server must not execute old
// requests; clients wait for the match before sending). Replies are TRANSIENT_LOCAL with a short
// KEEP_LAST history so that a reply written before the server's writer has matched the client's
// reader (discovery is not symmetric) still reaches it; a client ignores replies it did not ask
// for (related sample identity).
struct RequestReplyQosOptions {
  std::int32_t request_depth = 64;
  std::int32_t reply_depth = 64;
  std::uint32_t heartbeat_period_ms = 100;
};
eprosima::fastdds::dds::DataWriterQos RequestWriterQos(const RequestReplyQosOptions& options = {});
eprosima::fastdds::dds::DataReaderQos RequestReaderQos(const RequestReplyQosOptions& options = {});
eprosima::fastdds::dds::DataWriterQos ReplyWriterQos(const RequestReplyQosOptions& options = {});
eprosima::fastdds::dds::DataReaderQos ReplyReaderQos(const RequestReplyQosOptions& options = {});

}  // namespace colocate::dds
