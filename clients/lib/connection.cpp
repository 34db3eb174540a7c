#include "clients/lib/connection.hpp"

#include <sstream>

#include "idl/dds/request_reply.hpp"

namespace colocate::client {

std::string FormatSeconds(std::chrono::milliseconds duration) {
  std::ostringstream out;
  out << static_cast<double>(duration.count()) / 1000.0;
  return out.str();
}

NoServerError::NoServerError(int domain_id, std::chrono::milliseconds timeout)
    : std::runtime_error("no Colocate server answered on domain " + std::to_string(domain_id) +
                         " within " + FormatSeconds(timeout) + " s") {}

Connection::Connection(const ConnectionOptions& options) : options_(options) {
  if (options.client_id_prefix.empty() || options.client_id_prefix.size() > 40) {
    throw std::invalid_argument("client_id_prefix must be 1..40 characters, got " +
                                std::to_string(options.client_id_prefix.size()));
  }
  client_id_ = dds::MakeClientId(options.client_id_prefix);
  dds::ParticipantOptions participant;
  participant.domain_id = options.domain_id;
  participant.name = options.name;
  participant.profiles_file = options.profiles_file;
  participant.use_environment_profiles = options.use_environment_profiles;
  participant.partition = options.partition;
  participant.security_identity_dir = options.security_identity_dir;
  participant.allow_insecure_network = options.allow_insecure_network;
  participant_ = std::make_unique<dds::Participant>(participant);
}

Connection::~Connection() = default;

}  // namespace colocate::client
