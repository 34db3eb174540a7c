// The command-line parser both programs use: values, flags, repeatable options, numbers, and
// the mistakes a new user makes (issue 15), each a usage error naming the option.
#include "idl/cli/args.hpp"

#include <gtest/gtest.h>

namespace colocate::cli {
namespace {

const std::vector<OptionSpec> kSpecs = {
    {"samples", "FILE", "input"},
    {"out", "FILE", "output"},
    {"offset-mm", "MM", "a signed number"},
    {"session", "NAME", "repeatable", true},
    {"json", "", "a flag"},
    {"width-mm", "MM", "paired"},
    {"height-mm", "MM", "paired"},
};

std::string UsageMessage(const std::vector<std::string>& argv) {
  try {
    const Args args(argv, kSpecs);
    RequireNoPositional(args);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(ArgsTest, ValuesFlagsRepeatsAndNumbers) {
  const Args args({"--samples", "IN.csv", "--json", "--session", "a", "--session=b", "--offset-mm",
                   "-2.5", "--out", "-"},
                  kSpecs);
  EXPECT_EQ(args.Required("samples"), "IN.csv");
  EXPECT_TRUE(args.Has("json"));
  EXPECT_EQ(args.All("session"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(args.Number("offset-mm", 0.0), -2.5);  // negative numbers are values
  EXPECT_EQ(args.Get("out", ""), "-");             // "-" (standard input or output) too
  EXPECT_TRUE(args.positional().empty());
}

TEST(ArgsTest, MistakesAreUsageErrorsNamingTheOption) {
  EXPECT_EQ(UsageMessage({"--samples", "--out", "X.csv"}),
            "--samples needs a value, got the option --out (write --samples=--out if that is the "
            "value)");
  EXPECT_EQ(UsageMessage({"--samples=--out"}), "");  // said inline, it is meant
  EXPECT_EQ(UsageMessage({"--samples"}), "--samples needs a value");
  EXPECT_EQ(UsageMessage({"--json", "yes"}).rfind("unexpected argument 'yes'", 0), 0u)
      << UsageMessage({"--json", "yes"});
  EXPECT_EQ(UsageMessage({"--json=yes"}), "--json takes no value");
  EXPECT_EQ(UsageMessage({"--bogus", "1"}), "unknown option --bogus");
  EXPECT_EQ(UsageMessage({"--out", "a", "--out", "b"}), "--out given more than once");
  const Args comma({"--offset-mm", "1,5"}, kSpecs);
  try {
    comma.Number("offset-mm", 0.0);
    ADD_FAILURE() << "a decimal comma was accepted";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), "--offset-mm: '1,5' is not a finite number");
  }
}

TEST(ArgsTest, PairedOptionsComeTogetherAndPositive) {
  EXPECT_FALSE(OptionalPositivePair(Args({}, kSpecs), "width-mm", "height-mm").has_value());
  const auto size = OptionalPositivePair(Args({"--width-mm", "1200", "--height-mm", "900"}, kSpecs),
                                         "width-mm", "height-mm");
  ASSERT_TRUE(size.has_value());
  EXPECT_EQ(*size, std::make_pair(1200.0, 900.0));
  for (const std::vector<std::string>& argv :
       {std::vector<std::string>{"--width-mm", "1200"},
        std::vector<std::string>{"--width-mm", "0", "--height-mm", "900"}}) {
    try {
      OptionalPositivePair(Args(argv, kSpecs), "width-mm", "height-mm");
      ADD_FAILURE() << argv.size() << " arguments accepted";
    } catch (const UsageError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--width-mm and --height-mm ", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace colocate::cli
