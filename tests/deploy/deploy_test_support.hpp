#pragma once

// What the deploy/ tests share: reading back a file a script or a server wrote.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace colocate::deploy_testing {

// The whole of `path`; empty when it cannot be opened.
inline std::string Read(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace colocate::deploy_testing
