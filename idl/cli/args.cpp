#include "idl/cli/args.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace colocate::cli {
namespace {

double ParseFiniteNumber(const std::string& text, const std::string& what) {
  // std::from_chars: plain decimal or exponent forms only (no hex, no locale decimal point).
  double value = 0.0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+') ++first;
  const auto [end, error] = std::from_chars(first, last, value);
  if (text.empty() || error != std::errc() || end != last || !std::isfinite(value)) {
    throw UsageError(what + ": '" + text + "' is not a finite number");
  }
  return value;
}

}  // namespace

Args::Args(const std::vector<std::string>& argv, const std::vector<OptionSpec>& specs) {
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      help_ = true;
      continue;
    }
    if (arg.rfind("--", 0) != 0) {
      positional_.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2);
    std::optional<std::string> inline_value;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const OptionSpec* spec = nullptr;
    for (const auto& s : specs) {
      if (s.name == name) spec = &s;
    }
    if (spec == nullptr) throw UsageError("unknown option --" + name);
    if (!spec->repeatable && values_.count(name)) {
      throw UsageError("--" + name + " given more than once");
    }
    if (spec->value_name.empty()) {
      if (inline_value) throw UsageError("--" + name + " takes no value");
      values_[name].push_back("");
      continue;
    }
    if (inline_value) {
      values_[name].push_back(*inline_value);
    } else {
      if (i + 1 >= argv.size()) throw UsageError("--" + name + " needs a value");
      // `--samples --out X` forgot the file: refuse a value that looks like an option rather
      // than take "--out" as a file name. A lone "-" and negative numbers are values; a value
      // that does start with "--" can be given inline (--name=--odd).
      if (argv[i + 1].rfind("--", 0) == 0) {
        throw UsageError("--" + name + " needs a value, got the option " + argv[i + 1] +
                         " (write --" + name + "=" + argv[i + 1] + " if that is the value)");
      }
      values_[name].push_back(argv[++i]);
    }
  }
}

std::string Args::Required(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) throw UsageError("--" + name + " is required");
  return it->second.back();
}

std::optional<std::string> Args::Optional(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second.back();
}

std::string Args::Get(const std::string& name, const std::string& fallback) const {
  return Optional(name).value_or(fallback);
}

std::vector<std::string> Args::All(const std::string& name) const {
  const auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

double Args::Number(const std::string& name, double fallback) const {
  const auto value = Optional(name);
  return value ? ParseFiniteNumber(*value, "--" + name) : fallback;
}

long Args::Integer(const std::string& name, long fallback) const {
  const auto value = Optional(name);
  if (!value) return fallback;
  const double number = ParseFiniteNumber(*value, "--" + name);
  if (number != std::floor(number)) throw UsageError("--" + name + ": expected an integer");
  return static_cast<long>(number);
}

std::string FormatHelp(const std::string& usage, const std::string& description,
                       const std::vector<OptionSpec>& specs) {
  std::ostringstream out;
  out << "usage: " << usage << "\n\n" << description << "\n";
  if (!specs.empty()) {
    out << "\noptions:\n";
    for (const auto& s : specs) {
      std::string left = "--" + s.name + (s.value_name.empty() ? "" : " " + s.value_name);
      out << "  " << left;
      out << std::string(left.size() < 30 ? 30 - left.size() : 1, ' ') << s.help << "\n";
    }
  }
  return out.str();
}

bool PrintHelpIfAsked(const Args& args, const std::string& usage, const std::string& description,
                      const std::vector<OptionSpec>& specs) {
  if (!args.help()) return false;
  std::cout << FormatHelp(usage, description, specs);
  return true;
}

void RequireNoPositional(const Args& args) {
  if (!args.positional().empty()) {
    throw UsageError("unexpected argument '" + args.positional().front() + "'");
  }
}

std::uint32_t ParseSeed(const Args& args, const std::string& name, std::uint32_t fallback) {
  const long seed = args.Integer(name, static_cast<long>(fallback));
  if (seed < 0 || seed > 4294967295L) {
    throw UsageError("--" + name + ": must be an integer 0..4294967295");
  }
  return static_cast<std::uint32_t>(seed);
}

std::optional<std::pair<double, double>> OptionalPositivePair(const Args& args,
                                                              const std::string& first,
                                                              const std::string& second) {
  if (args.Has(first) != args.Has(second)) {
    throw UsageError("--" + first + " and --" + second + " go together");
  }
  if (!args.Has(first)) return std::nullopt;
  const double a = args.Number(first, 0.0), b = args.Number(second, 0.0);
  if (!(a > 0.0) || !(b > 0.0)) {
    throw UsageError("--" + first + " and --" + second + " must be positive numbers");
  }
  return std::make_pair(a, b);
}

std::vector<double> ParseNumberList(const std::string& text, std::size_t count,
                                    const std::string& what) {
  std::vector<double> values;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) values.push_back(ParseFiniteNumber(item, what));
  if (values.size() != count) {
    throw UsageError(what + ": expected " + std::to_string(count) +
                     " comma-separated numbers, got " + std::to_string(values.size()));
  }
  return values;
}

}  // namespace colocate::cli
