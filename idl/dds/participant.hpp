#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <fastdds/rtps/common/Guid.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace colocate::dds {

// Which transports a loopback participant uses. Both stay on this host.
//  kUdpLoopback:    UDPv4 bound to 127.0.0.1 only (the default: no state outside the process,
//                   nothing left behind when a process is SIGKILLed).
//  kUdpAndShm:      the same plus Fast DDS shared memory for data between local processes
//                   (faster, but a killed process leaves segments in /dev/shm).
enum class LoopbackTransport { kUdpLoopback, kUdpAndShm };

// How to build a participant. Defaults: loopback only, as ROS 2 does with ROS_LOCALHOST_ONLY.
// Only an XML profile (profiles_file, or FASTRTPS_DEFAULT_PROFILES_FILE in the environment when
// use_environment_profiles) may open the network.
struct ParticipantOptions {
  // 0..232, and 7400 + 250 * domain_id + 11 + 2 * (initial_peers_range - 1) <= 65535 (the RTPS
  // port formula): with the default range of 64, domains 0..231.
  int domain_id = 0;
  std::string name = "colocate";
  // A Fast DDS XML profiles file to load instead of the loopback settings. Empty: none.
  std::string profiles_file;
  // The participant profile of that file to use; empty: the file's default participant profile.
  std::string profile_name;
  // When profiles_file is empty, honour FASTRTPS_DEFAULT_PROFILES_FILE.
  bool use_environment_profiles = true;
  LoopbackTransport transport = LoopbackTransport::kUdpLoopback;
  // The DDS partition of the participant's Publisher and Subscriber; empty: the default
  // partition. Endpoints only match within the same partition, so tests that happen to share a
  // domain id stay apart, and one domain can hold several isolated setups.
  std::string partition;
  // Discovery: participant announcements at start (count, period). Defaults 10 every 50 ms:
  // Fast DDS's 5 every 100 ms leaves a 1-3 s discovery tail on a busy host.
  std::uint32_t initial_announcements = 10;
  std::uint32_t announcement_period_ms = 50;
  // Periodic participant announcements afterwards. Default 500 ms (Fast DDS: 3 s): a
  // participant that missed a peer's first reply would otherwise wait up to 3 s to discover it
  // (measured: a new application's first profile took 2.7 s median behind a busy server).
  // Loopback traffic of a few hundred bytes per participant per period.
  std::uint32_t periodic_announcement_ms = 500;
  // How many participants per domain on this host can be reached through the initial peer
  // 127.0.0.1 (participant ids 0..range-1). Fast DDS's default is 4; a server with 32 clients
  // needs more.
  std::uint32_t initial_peers_range = 64;
  // DDS-Security: an identity directory made by deploy/pki.sh (DIR/NAME: its certificate, key,
  // the CA, the signed governance and permissions, the CA's CRL when present). Empty (the
  // default): no security. Applies to loopback participants and to XML profiles alike.
  std::string security_identity_dir;
  // A profile that opens the network (see OpensNetwork) is refused without a security identity
  // unless this is true (`--insecure`); then every start warns on stderr. Default false.
  bool allow_insecure_network = false;
};

// True when a participant with this QoS can be reached from beyond this host: builtin
// transports, or a user transport other than shared memory that is not whitelisted to loopback
// (127.0.0.1, lo) only.
bool OpensNetwork(const eprosima::fastdds::dds::DomainParticipantQos& qos);

// The largest domain id whose RTPS ports (7400 + 250 * domain + 11 + 2 * (range - 1)) stay
// within 65535 with `initial_peers_range` initial peers, and at most Fast DDS's 232: 231 for
// the default range of 64.
constexpr int MaxDomainId(
    std::uint32_t initial_peers_range = ParticipantOptions{}.initial_peers_range) {
  const long by_ports =
      (65535L - 7400L - 11L - 2L * (static_cast<long>(initial_peers_range) - 1)) / 250L;
  return static_cast<int>(by_ports < 232 ? by_ports : 232);
}

// The QoS of a loopback-only participant (see ParticipantOptions), with the DDS-Security
// properties of options.security_identity_dir when set. Throws std::invalid_argument for a
// domain id outside 0..232 or a zero announcement period, std::runtime_error naming the missing
// file of an incomplete identity directory.
eprosima::fastdds::dds::DomainParticipantQos LoopbackParticipantQos(
    const ParticipantOptions& options);

// The XML profiles file the options select: options.profiles_file, else (when allowed) the
// environment's FASTRTPS_DEFAULT_PROFILES_FILE, else empty (loopback).
std::string SelectedProfilesFile(const ParticipantOptions& options);

class PeerDirectory;

// What a discovered remote participant announced about its identity (DDS-Security).
// Invariant: subject and refusal are never both set; both empty when !announced.
struct PeerIdentity {
  // True once its identity token (`dds.cert.sn`) was seen.
  bool announced = false;
  // Its certificate subject in RFC 2253 form ("CN=admin,OU=admin,O=Colocate"), set only when
  // the announced subject hashes to its GUID prefix (peer_identity.hpp): Fast DDS never checks
  // the announced string itself.
  std::string subject;
  // Why the announced subject is not trusted (the digest does not match, or it cannot be
  // rebuilt), naming the subject and the GUID prefix.
  std::string refusal;
};

// True when `peer`'s subject is verified and one of its attributes is OU=`role` (pki.sh puts
// the role there: "CN=server,OU=server,O=Colocate" has role "server").
bool HasRole(const PeerIdentity& peer, const std::string& role);

// A DomainParticipant with one Publisher and one Subscriber, Colocate's types registered and a
// topic cache. Owns everything it creates: the destructor deletes every contained entity (after
// the endpoint owners below have detached their listeners) and then the participant.
// Invariant: get() is a valid, enabled participant for the object's lifetime.
// Not copyable or movable (endpoints keep a reference to it).
class Participant {
 public:
  // Throws std::runtime_error naming the profiles file or the domain when Fast DDS refuses, and
  // when the profile opens the network without a security identity (unless
  // allow_insecure_network, which prints a warning instead).
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* get() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }
  int domain_id() const { return domain_id_; }
  // True when the participant was built from LoopbackParticipantQos (no XML profile).
  bool loopback_only() const { return profiles_file_.empty(); }
  const std::string& profiles_file() const { return profiles_file_; }
  // True when the participant runs with a DDS-Security identity.
  bool secured() const { return !security_identity_dir_.empty(); }
  // The identity directory (absolute) when secured(), else empty.
  const std::string& security_identity_dir() const { return security_identity_dir_; }
  // The certificate subject of a discovered remote participant, in RFC 2253 form (CN first for
  // pki.sh's: "CN=admin,OU=admin,O=Colocate"), by the participant's GUID prefix (the first 12
  // bytes of every GUID and instance handle of its endpoints). Only a subject verified against
  // the GUID prefix, which the PKI-DH handshake binds to the certificate (see PeerIdentity);
  // with security on, Fast DDS only reports a participant once it has authenticated and its
  // permissions were validated. Empty when unknown, unverified or without security.
  // Thread-safe.
  std::string PeerSubject(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const;
  // The same for the participant of the endpoint whose instance handle is `handle` (e.g.
  // SampleInfo::publication_handle).
  std::string PeerSubject(const eprosima::fastrtps::rtps::InstanceHandle_t& handle) const;
  // Everything known about that participant's identity, the refusal reason included.
  PeerIdentity Peer(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const;
  PeerIdentity Peer(const eprosima::fastrtps::rtps::InstanceHandle_t& handle) const;
  // The GUID prefix of the participant an endpoint's instance handle belongs to.
  static eprosima::fastrtps::rtps::GuidPrefix_t ParticipantPrefixOf(
      const eprosima::fastrtps::rtps::InstanceHandle_t& handle);
  // Calls `on_change(prefix)` after each change of what Peer(prefix) answers (an identity
  // announcement recorded, the participant gone), on Fast DDS's discovery thread and with no
  // lock of the participant held, until RemoveIdentityListener(token) with the token it
  // returns. A listener that found a peer unknown is therefore called again once it is known.
  // Thread-safe; RemoveIdentityListener waits for that listener's calls in progress, so a
  // listener may add or remove others but never remove itself. What a listener throws is
  // logged, never passed to Fast DDS.
  int AddIdentityListener(
      std::function<void(const eprosima::fastrtps::rtps::GuidPrefix_t&)> on_change);
  void RemoveIdentityListener(int token);
  // Records the identity token subject `oneline_subject` announced by the participant `prefix`,
  // as the discovery listener does for every announcement (checked against the prefix). Public
  // so that a test can replay what a modified peer would announce: stock Fast DDS builds the
  // token from the certificate and offers no way to set it.
  void RecordPeerAnnouncement(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix,
                              const std::string& oneline_subject);

  // The topic `name` of the type that `type` supports, created on first use. The type is
  // registered under its own name. Throws std::runtime_error when the name is already used
  // with another type. Thread-safe: threads asking for one name at once get the one topic.
  eprosima::fastdds::dds::Topic* GetTopic(const std::string& name,
                                          eprosima::fastdds::dds::TypeSupport type);

  // A content-filtered view of topic `name` (created on first use under `filter_name`).
  // Thread-safe, as GetTopic.
  eprosima::fastdds::dds::ContentFilteredTopic* GetFilteredTopic(
      const std::string& filter_name, const std::string& name,
      eprosima::fastdds::dds::TypeSupport type, const std::string& expression,
      const std::vector<std::string>& parameters);

 private:
  eprosima::fastdds::dds::Topic* GetTopicLocked(const std::string& name,
                                                eprosima::fastdds::dds::TypeSupport type);

  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  int domain_id_ = 0;
  std::string profiles_file_;
  std::string security_identity_dir_;
  std::unique_ptr<PeerDirectory> peers_;
  std::mutex topics_mutex_;  // guards topics_ and filtered_topics_
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::map<std::string, eprosima::fastdds::dds::ContentFilteredTopic*> filtered_topics_;
};

}  // namespace colocate::dds
