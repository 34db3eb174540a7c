#include "idl/dds/participant.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>

#include <algorithm>
#include <condition_variable>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <fastdds/rtps/common/Token.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>

#include "idl/colocateTypeObject.h"
#include "idl/dds/peer_identity.hpp"
#include "idl/dds/security.hpp"

namespace colocate::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

constexpr int kMaxUdpDomainId = 232;  // 7400 + 250 * domain + offsets must stay below 65536

// This host's interfaces: their IPv4 addresses and names (whitelists may name either).
std::vector<std::string> HostInterfaces() {
  std::vector<std::string> out;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return out;
  for (const ifaddrs* at = list; at != nullptr; at = at->ifa_next) {
    if (at->ifa_name != nullptr) out.emplace_back(at->ifa_name);
    if (at->ifa_addr == nullptr || at->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN] = {};
    const auto* address = reinterpret_cast<const sockaddr_in*>(at->ifa_addr);
    if (::inet_ntop(AF_INET, &address->sin_addr, text, sizeof text) != nullptr) {
      out.emplace_back(text);
    }
  }
  ::freeifaddrs(list);
  return out;
}

// A UDPv4 transport whose whitelist names only addresses this host does not have opens no
// socket at all: Fast DDS still creates the participant, which then reaches nobody while its
// program reports ready (the shipped LAN profile's placeholder address does exactly that).
// Refused here, naming the transport and the addresses.
void RequireWhitelistedInterfacesExist(const fdds::DomainParticipantQos& qos,
                                       const std::string& profiles_file) {
  const std::vector<std::string> host = HostInterfaces();
  for (const auto& transport : qos.transport().user_transports) {
    const auto udp =
        std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(transport);
    if (!udp || udp->interfaceWhiteList.empty()) continue;
    std::string listed;
    bool found = false;
    for (const std::string& entry : udp->interfaceWhiteList) {
      listed += (listed.empty() ? "" : ", ") + entry;
      found = found || std::find(host.begin(), host.end(), entry) != host.end();
    }
    if (!found) {
      throw std::runtime_error(
          "the profiles file '" + profiles_file + "' whitelists " + listed +
          " for a UDPv4 transport, and no interface of this host has that address or name: the "
          "participant would open no network socket. Set interfaceWhiteList to this host's "
          "address on the workbench network");
    }
  }
}

Locator_t LoopbackLocator() {
  Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(locator, 127, 0, 0, 1);
  locator.port = 0;  // 0: Fast DDS fills in the well-known port of this participant / peer
  return locator;
}

// Content filters need the TypeObjects; register them once per process.
void RegisterTypeObjectsOnce() {
  static std::once_flag once;
  std::call_once(once, [] { registercolocateTypes(); });
}

// Fast DDS's default log consumer writes every entry, errors included, to standard output,
// where a program's --json answer goes: a secured participant's teardown ("Cannot encrypt
// ACKNACK submessage") once broke a `result get --json` that way. Every entry goes to standard
// error instead; once per process, before the first participant.
void RouteFastDdsLogToStderrOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    auto consumer = std::make_unique<fdds::StdoutErrConsumer>();
    consumer->stderr_threshold(fdds::Log::Kind::Info);
    fdds::Log::ClearConsumers();
    fdds::Log::RegisterConsumer(std::move(consumer));
  });
}

}  // namespace

// Remembers the identity token subject of every discovered participant, and whether it is the
// subject of the certificate the participant authenticated with (see PeerIdentity).
class PeerDirectory : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(
      fdds::DomainParticipant*,
      eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    const auto prefix = info.info.m_guid.guidPrefix;
    if (info.status == Info::REMOVED_PARTICIPANT || info.status == Info::DROPPED_PARTICIPANT) {
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        peers_.erase(prefix);
      }
      Notify(prefix);
      return;
    }
    const std::string* subject = eprosima::fastrtps::rtps::DataHolderHelper::find_property_value(
        info.info.identity_token_, "dds.cert.sn");
    if (subject != nullptr) Record(prefix, *subject);
  }
  void Record(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix, const std::string& oneline) {
    PeerIdentity peer;
    peer.announced = true;
    const AnnouncedSubjectCheck check = CheckAnnouncedSubject(oneline, prefix);
    if (check.verified) {
      peer.subject = Rfc2253(oneline);
    } else {
      peer.refusal = check.reason;
    }
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      peers_[prefix] = std::move(peer);
    }
    Notify(prefix);
  }
  int AddListener(std::function<void(const eprosima::fastrtps::rtps::GuidPrefix_t&)> on_change) {
    const std::lock_guard<std::mutex> lock(listeners_mutex_);
    auto listener = std::make_shared<Listener>();
    listener->on_change = std::move(on_change);
    listeners_.emplace(++last_token_, std::move(listener));
    return last_token_;
  }
  // Waits for the listener's calls in progress (on other threads) to end.
  void RemoveListener(int token) {
    std::unique_lock<std::mutex> lock(listeners_mutex_);
    const auto it = listeners_.find(token);
    if (it == listeners_.end()) return;
    const std::shared_ptr<Listener> listener = it->second;
    listeners_.erase(it);
    calls_ended_.wait(lock, [&] { return listener->calls == 0; });
  }
  // Fast DDS announces the subject in OpenSSL's one-line form, "/O=Colocate/OU=app/CN=app";
  // the RFC 2253 form (what permissions documents name) lists the same parts last first.
  static std::string Rfc2253(const std::string& oneline) {
    if (oneline.empty() || oneline[0] != '/') return oneline;
    std::vector<std::string> parts;
    std::size_t at = 1;
    while (at <= oneline.size()) {
      const std::size_t next = std::min(oneline.find('/', at), oneline.size());
      parts.push_back(oneline.substr(at, next - at));
      at = next + 1;
    }
    std::string out;
    for (auto it = parts.rbegin(); it != parts.rend(); ++it) out += (out.empty() ? "" : ",") + *it;
    return out;
  }
  PeerIdentity Find(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = peers_.find(prefix);
    return it == peers_.end() ? PeerIdentity{} : it->second;
  }

 private:
  struct Listener {
    std::function<void(const eprosima::fastrtps::rtps::GuidPrefix_t&)> on_change;
    int calls = 0;  // in progress; guarded by listeners_mutex_
  };

  // Called after the change is visible to Find (outside mutex_), so a listener that finds the
  // peer unknown before the call is called again once it is known. The listeners run with no
  // lock of this directory held: one may add or remove listeners (a subscription made or
  // destroyed in an application's callback) without deadlocking the discovery thread.
  void Notify(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) {
    std::vector<std::shared_ptr<Listener>> listeners;
    {
      const std::lock_guard<std::mutex> lock(listeners_mutex_);
      for (const auto& [token, listener] : listeners_) {
        ++listener->calls;
        listeners.push_back(listener);
      }
    }
    for (const auto& listener : listeners) {
      try {
        listener->on_change(prefix);
      } catch (const std::exception& e) {  // never into Fast DDS's discovery thread
        std::cerr << "colocate: an identity listener failed: " << e.what() << std::endl;
      }
      {
        const std::lock_guard<std::mutex> lock(listeners_mutex_);
        --listener->calls;
      }
      calls_ended_.notify_all();
    }
  }

  mutable std::mutex mutex_;
  std::map<eprosima::fastrtps::rtps::GuidPrefix_t, PeerIdentity> peers_;
  std::mutex listeners_mutex_;  // guards listeners_, last_token_ and each Listener::calls
  std::condition_variable calls_ended_;
  std::map<int, std::shared_ptr<Listener>> listeners_;
  int last_token_ = 0;
};

fdds::DomainParticipantQos LoopbackParticipantQos(const ParticipantOptions& options) {
  if (options.domain_id < 0 || options.domain_id > kMaxUdpDomainId) {
    throw std::invalid_argument("domain_id " + std::to_string(options.domain_id) +
                                " is outside 0.." + std::to_string(kMaxUdpDomainId));
  }
  if (options.periodic_announcement_ms == 0) {
    throw std::invalid_argument("periodic_announcement_ms must be > 0");
  }
  if (options.announcement_period_ms == 0) {
    throw std::invalid_argument("announcement_period_ms must be > 0");
  }
  if (options.initial_peers_range == 0) {
    throw std::invalid_argument("initial_peers_range must be > 0");
  }
  // RTPS well-known ports: 7400 + 250 * domain + 11 + 2 * participant id. The initial peers
  // cover participant ids 0..range-1; past 65535 Fast DDS fails at run time.
  const long highest_port = 7400L + 250L * options.domain_id + 11L +
                            2L * (static_cast<long>(options.initial_peers_range) - 1);
  if (highest_port > 65535) {
    throw std::invalid_argument(
        "domain_id " + std::to_string(options.domain_id) + " with initial_peers_range " +
        std::to_string(options.initial_peers_range) + " needs UDP port " +
        std::to_string(highest_port) + " > 65535; use a smaller domain id or range");
  }
  fdds::DomainParticipantQos qos;
  qos.name(options.name);

  // No builtin transports: they would add UDPv4 on every interface and multicast discovery.
  qos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  udp->maxInitialPeersRange = options.initial_peers_range;
  qos.transport().user_transports.push_back(udp);
  if (options.transport == LoopbackTransport::kUdpAndShm) {
    qos.transport().user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  }

  auto& builtin = qos.wire_protocol().builtin;
  // Discovery by unicast to 127.0.0.1 only: a metatraffic unicast locator on loopback (its
  // presence also keeps Fast DDS from adding the multicast group) and loopback initial peers.
  builtin.metatrafficUnicastLocatorList.push_back(LoopbackLocator());
  builtin.initialPeersList.push_back(LoopbackLocator());
  builtin.discovery_config.initial_announcements.count = options.initial_announcements;
  builtin.discovery_config.initial_announcements.period =
      eprosima::fastrtps::Duration_t(0, options.announcement_period_ms * 1'000'000u);
  builtin.discovery_config.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(
      static_cast<std::int32_t>(options.periodic_announcement_ms / 1000),
      (options.periodic_announcement_ms % 1000) * 1'000'000u);
  if (options.transport == LoopbackTransport::kUdpLoopback) {
    // User data on loopback UDP. (With SHM the list stays empty so that Fast DDS announces the
    // SHM locator as well as the whitelisted UDP one.)
    qos.wire_protocol().default_unicast_locator_list.push_back(LoopbackLocator());
  }
  if (!options.security_identity_dir.empty()) {
    AddSecurityProperties(LoadSecurityIdentity(options.security_identity_dir), qos);
  }
  return qos;
}

bool OpensNetwork(const fdds::DomainParticipantQos& qos) {
  if (qos.transport().use_builtin_transports) return true;
  for (const auto& transport : qos.transport().user_transports) {
    if (std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(
            transport)) {
      continue;
    }
    const auto socket =
        std::dynamic_pointer_cast<eprosima::fastdds::rtps::SocketTransportDescriptor>(transport);
    if (!socket || socket->interfaceWhiteList.empty()) return true;
    for (const std::string& entry : socket->interfaceWhiteList) {
      if (entry != "127.0.0.1" && entry != "lo") return true;
    }
  }
  return false;
}

std::string SelectedProfilesFile(const ParticipantOptions& options) {
  if (!options.profiles_file.empty()) return options.profiles_file;
  if (options.use_environment_profiles) {
    if (const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); env && *env) {
      return env;
    }
  }
  return {};
}

Participant::Participant(const ParticipantOptions& options)
    : domain_id_(options.domain_id), profiles_file_(SelectedProfilesFile(options)) {
  RegisterTypeObjectsOnce();
  RouteFastDdsLogToStderrOnce();
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (profiles_file_.empty()) {
    qos = LoopbackParticipantQos(options);
  } else {
    // Load the process defaults first (they would otherwise be loaded by the first
    // create_participant and override the file's default profile).
    factory->load_profiles();
    if (factory->load_XML_profiles_file(profiles_file_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("Fast DDS refused the XML profiles file '" + profiles_file_ +
                               "' (missing or malformed; Fast DDS logs the reason)");
    }
    if (options.profile_name.empty()) {
      // Fast DDS 2.9 does not refresh the factory's default QoS when a file is loaded; setting
      // PARTICIPANT_QOS_DEFAULT re-reads it from the XML default participant profile.
      factory->set_default_participant_qos(fdds::PARTICIPANT_QOS_DEFAULT);
      factory->get_default_participant_qos(qos);
    } else if (factory->get_participant_qos_from_profile(options.profile_name, qos) !=
               ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("no participant profile '" + options.profile_name + "' in '" +
                               profiles_file_ + "'");
    }
    if (qos.name().to_string().empty() || qos.name().to_string() == "RTPSParticipant") {
      qos.name(options.name);
    }
    if (!options.security_identity_dir.empty()) {
      AddSecurityProperties(LoadSecurityIdentity(options.security_identity_dir), qos);
    }
  }
  if (!options.security_identity_dir.empty()) {
    security_identity_dir_ = LoadSecurityIdentity(options.security_identity_dir).dir;
  }
  if (!profiles_file_.empty()) RequireWhitelistedInterfacesExist(qos, profiles_file_);
  if (OpensNetwork(qos) && options.security_identity_dir.empty()) {
    const std::string where = profiles_file_.empty() ? std::string("these settings")
                                                     : "the profiles file '" + profiles_file_ + "'";
    if (!options.allow_insecure_network) {
      throw std::runtime_error(
          where +
          " opens the network, and no DDS-Security identity was given: anyone on the "
          "network could read every request and reply, forge profiles and acks, and activate or "
          "roll back results. Give --security DIR/NAME (an identity made by deploy/pki.sh), or "
          "--insecure to run unprotected anyway");
    }
    std::cerr << "WARNING: " << options.name << ": " << where
              << " opens the network WITHOUT DDS-Security (--insecure): anyone on the network "
                 "can read every request and reply, forge profiles and acks, and activate or "
                 "roll back results"
              << std::endl;
  }
  peers_ = std::make_unique<PeerDirectory>();
  participant_ =
      factory->create_participant(options.domain_id, qos, peers_.get(), fdds::StatusMask::none());
  if (participant_ == nullptr) {
    throw std::runtime_error("Fast DDS could not create a participant on domain " +
                             std::to_string(options.domain_id) +
                             (profiles_file_.empty() ? std::string(" (loopback)")
                                                     : " with profiles '" + profiles_file_ + "'") +
                             (security_identity_dir_.empty()
                                  ? std::string()
                                  : " with the DDS-Security identity '" + security_identity_dir_ +
                                        "' (Fast DDS refuses an expired, not yet valid or "
                                        "revoked certificate, a certificate or permissions "
                                        "not signed by its ca.cert.pem, and permissions whose "
                                        "subject or validity does not fit the certificate)"));
  }
  fdds::PublisherQos publisher_qos = fdds::PUBLISHER_QOS_DEFAULT;
  fdds::SubscriberQos subscriber_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  if (!options.partition.empty()) {
    publisher_qos.partition().push_back(options.partition.c_str());
    subscriber_qos.partition().push_back(options.partition.c_str());
  }
  publisher_ = participant_->create_publisher(publisher_qos);
  subscriber_ = participant_->create_subscriber(subscriber_qos);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw std::runtime_error("Fast DDS could not create the publisher or subscriber");
  }
}

Participant::~Participant() {
  participant_->set_listener(nullptr);
  // Endpoint owners (Writer, Reader, services) must be gone already; whatever remains (topics,
  // the publisher and subscriber) is deleted here, the participant last.
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

namespace {
eprosima::fastrtps::rtps::GuidPrefix_t PrefixOf(
    const eprosima::fastrtps::rtps::InstanceHandle_t& h) {
  eprosima::fastrtps::rtps::GuidPrefix_t prefix;
  for (std::size_t i = 0; i < prefix.size; ++i) prefix.value[i] = h.value[i];
  return prefix;
}
}  // namespace

PeerIdentity Participant::Peer(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const {
  return peers_->Find(prefix);
}

PeerIdentity Participant::Peer(const eprosima::fastrtps::rtps::InstanceHandle_t& handle) const {
  return peers_->Find(PrefixOf(handle));
}

std::string Participant::PeerSubject(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const {
  return peers_->Find(prefix).subject;
}

std::string Participant::PeerSubject(
    const eprosima::fastrtps::rtps::InstanceHandle_t& handle) const {
  return peers_->Find(PrefixOf(handle)).subject;
}

bool HasRole(const PeerIdentity& peer, const std::string& role) {
  if (peer.subject.empty()) return false;
  const std::string wanted = "OU=" + role;
  for (std::size_t at = 0;;) {
    const std::size_t next = peer.subject.find(',', at);
    if (peer.subject.compare(at, next == std::string::npos ? std::string::npos : next - at,
                             wanted) == 0) {
      return true;
    }
    if (next == std::string::npos) return false;
    at = next + 1;
  }
}

eprosima::fastrtps::rtps::GuidPrefix_t Participant::ParticipantPrefixOf(
    const eprosima::fastrtps::rtps::InstanceHandle_t& handle) {
  return PrefixOf(handle);
}

int Participant::AddIdentityListener(
    std::function<void(const eprosima::fastrtps::rtps::GuidPrefix_t&)> on_change) {
  return peers_->AddListener(std::move(on_change));
}

void Participant::RemoveIdentityListener(int token) { peers_->RemoveListener(token); }

void Participant::RecordPeerAnnouncement(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix,
                                         const std::string& oneline_subject) {
  peers_->Record(prefix, oneline_subject);
}

fdds::Topic* Participant::GetTopic(const std::string& name, fdds::TypeSupport type) {
  const std::lock_guard<std::mutex> lock(topics_mutex_);
  return GetTopicLocked(name, type);
}

fdds::Topic* Participant::GetTopicLocked(const std::string& name, fdds::TypeSupport type) {
  if (auto it = topics_.find(name); it != topics_.end()) {
    if (it->second->get_type_name() != type.get_type_name()) {
      throw std::runtime_error("topic '" + name + "' already exists with type " +
                               it->second->get_type_name() + ", not " + type.get_type_name());
    }
    return it->second;
  }
  const std::string type_name = type.get_type_name();
  if (participant_->find_type(type_name).empty() &&
      type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("Fast DDS refused to register type " + type_name);
  }
  fdds::Topic* topic = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) {
    throw std::runtime_error("Fast DDS could not create topic '" + name + "'");
  }
  topics_.emplace(name, topic);
  return topic;
}

fdds::ContentFilteredTopic* Participant::GetFilteredTopic(
    const std::string& filter_name, const std::string& name, fdds::TypeSupport type,
    const std::string& expression, const std::vector<std::string>& parameters) {
  const std::lock_guard<std::mutex> lock(topics_mutex_);
  if (auto it = filtered_topics_.find(filter_name); it != filtered_topics_.end()) {
    return it->second;
  }
  fdds::Topic* topic = GetTopicLocked(name, type);
  fdds::ContentFilteredTopic* filtered =
      participant_->create_contentfilteredtopic(filter_name, topic, expression, parameters);
  if (filtered == nullptr) {
    throw std::runtime_error("Fast DDS refused the content filter '" + expression + "' on '" +
                             name + "'");
  }
  filtered_topics_.emplace(filter_name, filtered);
  return filtered;
}

}  // namespace colocate::dds
