#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace colocate::cli {

// Thrown for a command line that cannot be run; main prints it with the usage hint, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One option a command accepts, for parsing and for --help.
struct OptionSpec {
  std::string name;         // without the leading "--"
  std::string value_name;   // empty for a flag without a value
  std::string help;         // one line, with units
  bool repeatable = false;  // may be given several times (values are collected in order)
};

// Parsed `--name value` options and flags of one command. Positional arguments are kept in
// order. Unknown options are a UsageError naming the option, and so is a value that looks like
// an option (`--samples --out X`; `--name=--value` says it is meant).
class Args {
 public:
  Args(const std::vector<std::string>& argv, const std::vector<OptionSpec>& specs);

  bool Has(const std::string& name) const { return values_.count(name) > 0; }
  // The option's value; UsageError "--name is required" when absent.
  std::string Required(const std::string& name) const;
  std::optional<std::string> Optional(const std::string& name) const;
  std::string Get(const std::string& name, const std::string& fallback) const;
  // All values of a repeatable option, in command-line order.
  std::vector<std::string> All(const std::string& name) const;
  // Parses the value as a finite number / integer; UsageError naming the option otherwise.
  double Number(const std::string& name, double fallback) const;
  long Integer(const std::string& name, long fallback) const;
  const std::vector<std::string>& positional() const { return positional_; }
  bool help() const { return help_; }

 private:
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positional_;
  bool help_ = false;
};

// Renders "usage: <usage>\n<description>\n\noptions:\n  --name VALUE  help" for --help.
std::string FormatHelp(const std::string& usage, const std::string& description,
                       const std::vector<OptionSpec>& specs);

// Prints FormatHelp(usage, description, specs) on stdout and returns true when --help was given.
bool PrintHelpIfAsked(const Args& args, const std::string& usage, const std::string& description,
                      const std::vector<OptionSpec>& specs);

// UsageError naming the first positional argument, for commands that take none.
void RequireNoPositional(const Args& args);

// A random seed option: an integer 0..4294967295 (UsageError naming the option otherwise).
std::uint32_t ParseSeed(const Args& args, const std::string& name, std::uint32_t fallback);

// Two options that go together, such as --width-mm and --height-mm: both absent (nullopt) or
// both positive numbers; UsageError naming them otherwise.
std::optional<std::pair<double, double>> OptionalPositivePair(const Args& args,
                                                              const std::string& first,
                                                              const std::string& second);

// Parses "a,b,c" into exactly `count` finite numbers; UsageError naming `what` otherwise.
std::vector<double> ParseNumberList(const std::string& text, std::size_t count,
                                    const std::string& what);

}  // namespace colocate::cli
