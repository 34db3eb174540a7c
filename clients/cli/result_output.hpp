#pragma once

#include <iostream>
#include <string>

#include "idl/cli/args.hpp"

// How the offline commands that compute a result show it: the result form is always written to
// --out; --json prints that same form on standard output in place of the human report (for
// scripts), so both say the same thing.
namespace colocate::cli {

inline OptionSpec JsonResultOption() {
  return {"json", "", "print the result (the form written to --out) as JSON instead of the report"};
}

// Json: the result form's JSON type (key order kept as the file has it).
template <class Json>
void PrintResult(const Args& args, const Json& result, const std::string& report,
                 const std::string& out_path) {
  if (args.Has("json")) {
    std::cout << result.dump(2) << "\n";
  } else {
    std::cout << report << "wrote " << out_path << "\n";
  }
}

}  // namespace colocate::cli
