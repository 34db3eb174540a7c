#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SampleIdentity.h>
#include <fastdds/rtps/common/WriteParams.h>

#include "idl/dds/endpoint.hpp"
#include "idl/dds/qos.hpp"
#include "idl/dds/topics.hpp"

// Request/reply by hand on Fast DDS 2.9 (it has no public Requester/Replier): a request topic
// `rq/<Service>Request` and a reply topic `rr/<Service>Reply`. Replies are correlated twice:
//  - on the wire, as ROS 2's rmw_fastrtps does: the reply is written with
//    related_sample_identity = the request's sample identity (writer GUID + sequence number,
//    unique per process run, so a stale reply never matches a new request);
//  - in the payload (client_id, request_id), for middlewares that drop the related identity.
// Each client reads the reply topic through a content filter `client_id = %0`, so it receives
// only its own replies.
namespace colocate::dds {

// Throws std::invalid_argument unless `client_id` is 1..64 characters of [A-Za-z0-9_.-] (it is
// quoted into the content filter's parameter, so quotes must never reach it).
void ValidateClientId(const std::string& client_id);
// A client id unique on this host and over time: `<prefix>-<pid>-<random hex>`.
std::string MakeClientId(const std::string& prefix);

// The client side of one service. Thread-safe: several threads may Call concurrently.
template <class Service>
class ServiceClient {
 public:
  using Request = typename Service::RequestType::type;
  using Reply = typename Service::ReplyType::type;

  ServiceClient(Participant& participant, std::string client_id,
                const eprosima::fastdds::dds::DataWriterQos& request_qos = RequestWriterQos(),
                const eprosima::fastdds::dds::DataReaderQos& reply_qos = ReplyReaderQos())
      : participant_(participant),
        client_id_((ValidateClientId(client_id), std::move(client_id))),
        requests_(participant, RequestTopicName<Service>(), request_qos),
        replies_(participant,
                 participant.GetFilteredTopic(ReplyTopicName<Service>() + "/" + client_id_,
                                              ReplyTopicName<Service>(),
                                              TypeSupportOf<typename Service::ReplyType>(),
                                              "client_id = %0", {"'" + client_id_ + "'"}),
                 reply_qos,
                 [this](const Reply& reply, const eprosima::fastdds::dds::SampleInfo& info) {
                   OnReply(reply, info);
                 }) {}

  const std::string& client_id() const { return client_id_; }
  // Replies for other clients that got past the content filter (should stay 0).
  std::uint64_t foreign_replies() const { return foreign_replies_.load(); }
  // With DDS-Security: replies dropped because their writer's participant is not a verified
  // server identity (OU=server), whatever their payload says (should stay 0).
  std::uint64_t non_server_replies() const { return non_server_replies_.load(); }

  // True once a server's request reader and reply writer are both matched.
  bool WaitForServer(std::chrono::milliseconds timeout) const { return WaitForServers(1, timeout); }
  // True once `count` servers' endpoints are matched (servers of several workbenches may share a
  // domain and partition; each answers only its own workbench's requests).
  bool WaitForServers(int count, std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    return requests_.WaitForReaders(count, timeout) &&
           replies_.WaitForWriters(count, std::chrono::duration_cast<std::chrono::milliseconds>(
                                              deadline - std::chrono::steady_clock::now()));
  }

  // Sends `request` (its client_id and request_id are set here) and returns its request id:
  // a new random one (not a counter: nobody can guess the next id of this client), or
  // `request_id` when non-zero (a resend of a request whose reply never came, e.g. by a
  // client that restarted and kept the id). Requests are VOLATILE: call WaitForServer first.
  // Throws WriteError when Fast DDS refuses.
  std::uint64_t Send(Request request, std::uint64_t request_id = 0) {
    std::uint64_t id = request_id;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      while (id == 0 || (request_id == 0 && pending_.count(id) > 0)) {
        id = ((static_cast<std::uint64_t>(random_ids_()) << 32) | random_ids_()) &
             static_cast<std::uint64_t>(INT64_MAX);
      }
      pending_[id];
    }
    request.client_id(client_id_);
    request.request_id(id);
    try {
      Write(id, request);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_.erase(id);
      throw;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_[id].request = std::move(request);
    }
    return id;
  }

  // Waits for the reply to request `id`; nullopt on timeout (the request stays forgotten).
  // While no reply has come the request is sent again, with the same request id, every
  // `resend_every`: a reply can be lost when the server's reply writer had not yet matched this
  // client's reader and newer replies pushed it out of the writer's history. The server answers
  // a repeated (client_id, request_id) from its cache of recent replies (or not at all while
  // the first is being served), so a solve is not run twice.
  std::optional<Reply> Wait(std::uint64_t id, std::chrono::milliseconds timeout,
                            std::chrono::milliseconds resend_every = std::chrono::seconds(2)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::unique_lock<std::mutex> lock(mutex_);
    auto it = pending_.find(id);
    if (it == pending_.end()) return std::nullopt;
    for (;;) {
      const auto now = std::chrono::steady_clock::now();
      const auto until = std::min(deadline, now + resend_every);
      if (arrived_.wait_until(lock, until, [&] { return Matches(it->second); })) break;
      if (std::chrono::steady_clock::now() >= deadline) {
        pending_.erase(it);
        return std::nullopt;
      }
      const Request again = it->second.request;
      lock.unlock();
      try {
        Write(id, again);
      } catch (const WriteError&) {
        // The history is full or the server is gone: try again at the next period.
      }
      lock.lock();
      it = pending_.find(id);
      if (it == pending_.end()) return std::nullopt;
    }
    std::optional<Reply> reply = std::move(it->second.replies.front());
    pending_.erase(it);
    return reply;
  }

  // Send + Wait, with one timeout for both, the server match included (`request_id` as Send).
  std::optional<Reply> Call(Request request, std::chrono::milliseconds timeout,
                            std::uint64_t request_id = 0) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    if (!WaitForServer(timeout)) return std::nullopt;
    const std::uint64_t id = Send(std::move(request), request_id);
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    return Wait(id, std::max(left, std::chrono::milliseconds(0)));
  }

 private:
  struct Pending {
    Request request;  // kept for resending
    // The sample identity of every transmission of this request (the first, then resends).
    std::vector<eprosima::fastrtps::rtps::SampleIdentity> identities;
    // Candidate replies with their related identity (checked once the identities are known).
    std::vector<Reply> replies;
    std::vector<eprosima::fastrtps::rtps::SampleIdentity> related;
  };

  // Writes one transmission of request `id` and records its sample identity.
  void Write(std::uint64_t id, const Request& request) {
    eprosima::fastrtps::rtps::WriteParams params;
    requests_.Write(request, params);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto it = pending_.find(id);
      if (it != pending_.end()) it->second.identities.push_back(params.sample_identity());
    }
    arrived_.notify_all();
  }

  // Keeps only the replies whose related identity is one of this request's transmissions (or
  // unknown: payload correlation only); true when one remains.
  bool Matches(Pending& pending) {
    if (pending.identities.empty()) return false;
    for (std::size_t i = 0; i < pending.replies.size();) {
      const auto& related = pending.related[i];
      if (related == eprosima::fastrtps::rtps::SampleIdentity::unknown() ||
          std::find(pending.identities.begin(), pending.identities.end(), related) !=
              pending.identities.end()) {
        if (i != 0) {
          std::swap(pending.replies[0], pending.replies[i]);
          std::swap(pending.related[0], pending.related[i]);
        }
        return true;
      }
      pending.replies.erase(pending.replies.begin() + static_cast<std::ptrdiff_t>(i));
      pending.related.erase(pending.related.begin() + static_cast<std::ptrdiff_t>(i));
    }
    return false;
  }

  void OnReply(const Reply& reply, const eprosima::fastdds::dds::SampleInfo& info) {
    if (reply.client_id() != client_id_) {  // the content filter should have dropped it
      foreign_replies_.fetch_add(1);
      return;
    }
    if (participant_.secured() && !FromAServer(info)) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto it = pending_.find(reply.request_id());
      if (it == pending_.end()) return;  // timed out, or a reply from before this client
      it->second.replies.push_back(reply);
      it->second.related.push_back(info.related_sample_identity);
    }
    arrived_.notify_all();
  }

  // With DDS-Security, whether the reply `info` describes was written by a server identity: the
  // writer's participant (the GUID prefix of SampleInfo::publication_handle, bound to its
  // certificate by the handshake) must have a verified subject with OU=server. Access control
  // already lets only the server role write reply topics; this also refuses an identity of the
  // same CA whose permissions were (mis)issued to grant them. A writer whose identity is not
  // known yet is dropped without a word (the resend brings the server's reply again); any other
  // is reported once.
  bool FromAServer(const eprosima::fastdds::dds::SampleInfo& info) {
    const PeerIdentity peer = participant_.Peer(info.publication_handle);
    if (!peer.announced) return false;
    if (HasRole(peer, "server")) return true;
    non_server_replies_.fetch_add(1);
    if (!reported_non_server_.exchange(true)) {
      std::cerr << "colocate: a '" << ReplyTopicName<Service>() << "' reply for client '"
                << client_id_ << "' from "
                << (peer.subject.empty()
                        ? "a participant whose identity is not verified (" + peer.refusal + ")"
                        : "'" + peer.subject + "'")
                << ", which is not a server identity (OU=server), was dropped (reported once)"
                << std::endl;
    }
    return false;
  }

  Participant& participant_;
  std::string client_id_;
  std::mutex mutex_;
  std::condition_variable arrived_;
  // The kernel's random numbers (getrandom): unpredictable ids, not a seeded sequence.
  std::random_device random_ids_;  // guarded by mutex_
  std::map<std::uint64_t, Pending> pending_;
  std::atomic<std::uint64_t> foreign_replies_{0};
  std::atomic<std::uint64_t> non_server_replies_{0};
  std::atomic<bool> reported_non_server_{false};
  // Declared last: destroyed first, so no callback runs into destroyed members.
  Writer<typename Service::RequestType> requests_;
  Reader<typename Service::ReplyType> replies_;
};

// Where a request came from; pass it back to ServiceServer::Reply.
// Invariant: requester is client_id without security, "<subject>|<client_id>" with it, and
// "unverified:<GUID prefix hex>|<client_id>" when refusal is set (then subject is empty).
struct RequestContext {
  eprosima::fastrtps::rtps::SampleIdentity identity;
  std::string client_id;
  std::uint64_t request_id = 0;
  // With DDS-Security: the certificate subject of the participant that wrote the request
  // (Participant::PeerSubject of its publication handle), e.g. "CN=admin,OU=admin,O=Colocate".
  // Empty without security.
  std::string subject;
  // Who asked, as reply caches and at-most-once records key it: the authenticated subject and
  // the payload's client id together, so that nobody can answer for or pre-empt another
  // identity's requests by naming its client id.
  std::string requester;
  // With DDS-Security: non-empty when the writing participant authenticated but announced a
  // certificate subject that is not its certificate's (PeerIdentity::refusal, naming the
  // subject and the GUID prefix). The request is then from nobody known: handlers refuse it
  // (STATUS_NOT_AUTHORIZED with this text) and record nothing under the claimed name.
  std::string refusal;
};

// The server side of one service. `on_request` runs on a Fast DDS thread: it must not block
// (queue the work); Reply may be called later from any thread.
template <class Service>
class ServiceServer {
 public:
  using Request = typename Service::RequestType::type;
  using Reply = typename Service::ReplyType::type;
  using Handler = std::function<void(const Request&, const RequestContext&)>;

  ServiceServer(Participant& participant, Handler on_request,
                const eprosima::fastdds::dds::DataReaderQos& request_qos = RequestReaderQos(),
                const eprosima::fastdds::dds::DataWriterQos& reply_qos = ReplyWriterQos())
      : participant_(participant),
        on_request_(std::move(on_request)),
        replies_(participant, ReplyTopicName<Service>(), reply_qos),
        requests_(std::make_unique<Reader<typename Service::RequestType>>(
            participant, RequestTopicName<Service>(), request_qos,
            [this](const Request& request, const eprosima::fastdds::dds::SampleInfo& info) {
              // No client id: oversized (BoundedPubSubType) or malformed; nobody to answer.
              if (request.client_id().empty()) {
                std::cerr << "colocate: a '" << RequestTopicName<Service>()
                          << "' request without a client id (oversized or malformed) was dropped"
                          << std::endl;
                return;
              }
              RequestContext context;
              context.identity = info.sample_identity;
              context.client_id = std::string(request.client_id());
              context.request_id = request.request_id();
              context.requester = context.client_id;
              if (participant_.secured()) {
                const PeerIdentity peer = participant_.Peer(info.publication_handle);
                if (!peer.announced) {  // not authenticated (yet): nobody to trust
                  std::cerr << "colocate: a '" << RequestTopicName<Service>()
                            << "' request from a participant of unknown identity was dropped"
                            << std::endl;
                  return;
                }
                if (!peer.refusal.empty()) {
                  context.refusal = peer.refusal;
                  std::string prefix;
                  for (std::size_t i = 0; i < 12; ++i) {
                    static const char* const kHex = "0123456789abcdef";
                    prefix += kHex[info.publication_handle.value[i] >> 4];
                    prefix += kHex[info.publication_handle.value[i] & 15];
                  }
                  context.requester = "unverified:" + prefix + "|" + context.client_id;
                } else {
                  context.subject = peer.subject;
                  context.requester = context.subject + "|" + context.client_id;
                }
              }
              on_request_(request, context);
            })) {}

  // Stops taking requests: the request reader is deleted (its listener detached first), so no
  // handler runs afterwards. Replies can still be sent. Call before tearing down what the
  // handler uses.
  void Close() { requests_.reset(); }

  // Writes `reply` for the request of `context` (its client_id and request_id are set here).
  // Throws WriteError when Fast DDS refuses.
  void SendReply(const RequestContext& context, Reply reply) {
    reply.client_id(context.client_id);
    reply.request_id(context.request_id);
    eprosima::fastrtps::rtps::WriteParams params;
    params.related_sample_identity(context.identity);
    std::lock_guard<std::mutex> lock(write_mutex_);
    replies_.Write(reply, params);
  }

  int matched_clients() const { return requests_ ? requests_->matched_writers() : 0; }
  // Waits until every matched client acknowledged every reply written (before shutting down).
  bool WaitForReplyAcknowledgments(std::chrono::milliseconds timeout) {
    return replies_.WaitForAcknowledgments(timeout);
  }

 private:
  Participant& participant_;
  Handler on_request_;
  std::mutex write_mutex_;
  Writer<typename Service::ReplyType> replies_;
  // Declared last: destroyed first, so no request arrives while the reply writer goes away.
  std::unique_ptr<Reader<typename Service::RequestType>> requests_;
};

}  // namespace colocate::dds
