#pragma once

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>

#include "idl/dds/participant.hpp"

// How a workbench application or a measurement client reaches the Colocate service: one DDS
// participant, loopback-only unless a Fast DDS XML profile opens the network.
namespace colocate::client {

// Where the service is. Defaults: domain 0, loopback only (as ROS 2 with ROS_LOCALHOST_ONLY),
// the default partition, FASTRTPS_DEFAULT_PROFILES_FILE honoured when set.
struct ConnectionOptions {
  // The DDS domain id, 0..232 (see dds::ParticipantOptions for the port limit). Default 0.
  int domain_id = 0;
  // A Fast DDS XML profiles file (e.g. deploy/*.xml) to use instead of the loopback settings.
  // Empty (default): loopback, or FASTRTPS_DEFAULT_PROFILES_FILE when use_environment_profiles.
  std::string profiles_file;
  bool use_environment_profiles = true;
  // The DDS partition the server publishes and listens in; empty (default): the default one.
  std::string partition;
  // The participant's name (visible during discovery: never a secret). Default "colocate-client".
  std::string name = "colocate-client";
  // Prefix of the client id that correlates requests and replies: "<prefix>-<pid>-<random>".
  // Must be 1..40 characters of [A-Za-z0-9_.-]. Default "client".
  std::string client_id_prefix = "client";
  // DDS-Security: the identity directory deploy/pki.sh made (DIR/NAME). Empty (default): none.
  std::string security_identity_dir;
  // Run a network-opening profile without security (warned on every start). Default false.
  bool allow_insecure_network = false;
};

// Thrown when no Colocate server answered within the timeout. what() is
// "no Colocate server answered on domain N within T s".
class NoServerError : public std::runtime_error {
 public:
  NoServerError(int domain_id, std::chrono::milliseconds timeout);
};

// Thrown when a server was matched but did not answer a request within the timeout.
class RequestTimeoutError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One participant shared by the subscriptions and clients built on it. Not copyable or movable
// (they keep a reference): create it first, destroy it last. Invariant: participant() is valid
// for the object's lifetime and client_id() passes dds::ValidateClientId.
class Connection {
 public:
  // Throws std::invalid_argument for a bad domain id or client id prefix, std::runtime_error
  // when Fast DDS refuses the participant (naming the profiles file or the domain).
  explicit Connection(const ConnectionOptions& options = {});
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  dds::Participant& participant() { return *participant_; }
  const ConnectionOptions& options() const { return options_; }
  int domain_id() const { return options_.domain_id; }
  // Unique on this host and over time; every client of this connection uses it.
  const std::string& client_id() const { return client_id_; }
  // True when no XML profile was loaded (the participant stays on 127.0.0.1).
  bool loopback_only() const { return participant_->loopback_only(); }

 private:
  ConnectionOptions options_;
  std::string client_id_;
  std::unique_ptr<dds::Participant> participant_;
};

// Seconds as the error messages print them ("2", "0.5").
std::string FormatSeconds(std::chrono::milliseconds duration);

}  // namespace colocate::client
