#include "clients/cli/service_options.hpp"

#include <cmath>

namespace colocate::cli {

std::vector<OptionSpec> ServiceOptionSpecs() {
  return {
      {"domain", "N", "DDS domain id of the server, 0..231 (default 0)"},
      {"timeout-s", "T", "how long to wait for the server, seconds (default 5)"},
      {"profiles", "FILE", "Fast DDS XML profile (deploy/*.xml); default: loopback only"},
      {"partition", "NAME", "DDS partition of the server (default: the default partition)"},
      {"workbench", "ID", "the workbench (default bench-1)"},
      {"security", "DIR/NAME",
       "DDS-Security identity made by deploy/pki.sh (DIR/NAME); default: none (loopback only)"},
      {"insecure", "", "allow a network-opening --profiles without --security (warned)"},
  };
}

std::vector<OptionSpec> WithServiceOptions(std::vector<OptionSpec> specs) {
  for (auto& s : ServiceOptionSpecs()) specs.push_back(std::move(s));
  return specs;
}

client::ConnectionOptions ConnectionOptionsFrom(const Args& args, const std::string& name) {
  client::ConnectionOptions options;
  const long domain = args.Integer("domain", 0);
  if (domain < 0 || domain > dds::MaxDomainId()) {
    throw UsageError("--domain must be 0.." + std::to_string(dds::MaxDomainId()) +
                     " (the RTPS ports of higher domains exceed 65535), got " +
                     std::to_string(domain));
  }
  options.domain_id = static_cast<int>(domain);
  options.profiles_file = args.Get("profiles", "");
  options.partition = args.Get("partition", "");
  options.name = "colocate-" + name;
  options.client_id_prefix = name;
  if (args.Has("security") && args.Has("insecure")) {
    throw UsageError("--insecure and --security contradict each other");
  }
  options.security_identity_dir = args.Get("security", "");
  options.allow_insecure_network = args.Has("insecure");
  return options;
}

std::chrono::milliseconds TimeoutFrom(const Args& args) {
  const double seconds = args.Number("timeout-s", 5.0);
  if (!(seconds > 0.0) || seconds > 86400.0) {
    throw UsageError("--timeout-s must be > 0 and at most 86400 s");
  }
  return std::chrono::milliseconds(static_cast<long long>(std::llround(seconds * 1000.0)));
}

std::string WorkbenchFrom(const Args& args) { return args.Get("workbench", "bench-1"); }

storage::MeasurementKind MeasurementKindFrom(const Args& args) {
  try {
    return storage::ParseMeasurementKind(args.Required("kind"), "--kind");
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

std::int64_t ParseResultId(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  long long id = 0;
  try {
    id = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || id <= 0) {
    throw UsageError(what + " must be a positive integer, got '" + text + "'");
  }
  return id;
}

}  // namespace colocate::cli
