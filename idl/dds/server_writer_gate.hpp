#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <iostream>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "idl/dds/participant.hpp"

namespace colocate::dds {

// Admits the samples of a state topic (profiles, device state) only from a server identity.
//
// With DDS-Security, the writer of each offered sample must belong to a participant whose
// certificate subject is verified and has OU=server (HasRole). Access control already lets only
// the server role write state topics; this also refuses an identity of the same CA whose
// permissions were (mis)issued to grant them, as the reply readers do (ServiceClient).
//
// Unlike a reply, a state sample is not resent: the server writes a profile once per change and
// the reader's TRANSIENT_LOCAL history delivers it once. So a sample whose writer's identity is
// not known yet is held, not dropped, and admitted or refused when its participant's
// announcement is recorded (Participant::AddIdentityListener); it is forgotten when that
// participant goes away unannounced. At most kMaxHeld are held (the oldest goes first).
// A refused sample is counted and reported once on stderr, and so is a forgotten one.
// `admit` runs on the reader's thread, or, for a held sample, on the discovery thread.
//
// Without security (no identities to check) every sample is admitted as offered.
// Invariant: `admit` is called one sample at a time, in the order the samples of one writer
// were offered. Thread-safe. Destroy it before the participant, after the reader that offers
// it samples (the destructor waits for an identity call in progress).
template <class Sample>
class ServerWriterGate {
 public:
  static constexpr std::size_t kMaxHeld = 256;
  using Admit = std::function<void(const Sample&)>;

  ServerWriterGate(Participant& participant, std::string topic_name, Admit admit)
      : participant_(participant), topic_name_(std::move(topic_name)), admit_(std::move(admit)) {
    if (participant_.secured()) {
      listener_ = participant_.AddIdentityListener(
          [this](const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) { OnIdentity(prefix); });
    }
  }
  ~ServerWriterGate() {
    if (listener_ != 0) participant_.RemoveIdentityListener(listener_);
  }
  ServerWriterGate(const ServerWriterGate&) = delete;
  ServerWriterGate& operator=(const ServerWriterGate&) = delete;

  // The reader's callback: admits, holds or refuses `sample`, written by the writer `info`
  // names (its publication_handle).
  void Offer(const Sample& sample, const eprosima::fastdds::dds::SampleInfo& info) {
    if (!participant_.secured()) {
      admit_(sample);
      return;
    }
    const auto prefix = Participant::ParticipantPrefixOf(info.publication_handle);
    std::lock_guard<std::mutex> lock(mutex_);
    // A writer with samples held keeps its order: the new one waits behind them.
    for (const auto& held : held_) {
      if (held.first == prefix) {
        Hold(prefix, sample);
        return;
      }
    }
    Decide(prefix, sample);
  }

  // Samples refused: their writer's identity is not a server's.
  std::uint64_t refused() const { return refused_.load(); }
  // Samples dropped undecided: held beyond kMaxHeld, or their participant went away unannounced.
  std::uint64_t forgotten() const { return forgotten_.load(); }
  // Samples waiting for their writer's identity.
  std::size_t held() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return held_.size();
  }

 private:
  // Under mutex_: admits, refuses or holds one sample of the participant `prefix`.
  void Decide(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix, const Sample& sample) {
    const PeerIdentity peer = participant_.Peer(prefix);
    if (!peer.announced) {
      Hold(prefix, sample);
    } else if (HasRole(peer, "server")) {
      admit_(sample);
    } else {
      Refuse(peer);
    }
  }

  void Hold(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix, const Sample& sample) {
    if (held_.size() == kMaxHeld) {
      held_.pop_front();
      Forget(1, "more samples than it holds (" + std::to_string(kMaxHeld) +
                    ") waited for their writers' identities");
    }
    held_.emplace_back(prefix, sample);
  }

  void Forget(std::size_t count, const std::string& why) {
    forgotten_.fetch_add(count);
    if (reported_forgotten_.exchange(true)) return;
    std::cerr << "colocate: '" << topic_name_ << "' samples were dropped unread: " << why
              << " (reported once)" << std::endl;
  }

  // The participant `prefix` was announced or went away: its held samples are decided now, in
  // order (forgotten if it went away unannounced).
  void OnIdentity(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Sample> mine;
    for (auto it = held_.begin(); it != held_.end();) {
      if (it->first == prefix) {
        mine.push_back(std::move(it->second));
        it = held_.erase(it);
      } else {
        ++it;
      }
    }
    if (mine.empty()) return;
    if (!participant_.Peer(prefix).announced) {
      Forget(mine.size(), "their writer's participant went away before its identity was known");
      return;
    }
    for (const Sample& sample : mine) {
      try {  // one failing admission never costs the samples behind it (state is not resent)
        Decide(prefix, sample);
      } catch (const std::exception& e) {
        std::cerr << "colocate: a '" << topic_name_ << "' sample was dropped: " << e.what()
                  << std::endl;
      }
    }
  }

  void Refuse(const PeerIdentity& peer) {
    refused_.fetch_add(1);
    if (reported_.exchange(true)) return;
    std::cerr << "colocate: a '" << topic_name_ << "' sample from "
              << (peer.subject.empty()
                      ? "a participant whose identity is not verified (" + peer.refusal + ")"
                      : "'" + peer.subject + "'")
              << ", which is not a server identity (OU=server), was dropped (reported once)"
              << std::endl;
  }

  Participant& participant_;
  const std::string topic_name_;
  const Admit admit_;
  int listener_ = 0;
  mutable std::mutex mutex_;  // held while admitting: one sample at a time, in order
  std::deque<std::pair<eprosima::fastrtps::rtps::GuidPrefix_t, Sample>> held_;
  std::atomic<std::uint64_t> refused_{0}, forgotten_{0};
  std::atomic<bool> reported_{false}, reported_forgotten_{false};
};

}  // namespace colocate::dds
