// Hostile strings are stored and read back verbatim, or refused with an error naming the field.
#include <gtest/gtest.h>

#include "storage/maintenance.hpp"
#include "storage/names.hpp"
#include "storage/reader.hpp"
#include "storage/store.hpp"
#include "tests/storage/storage_test_support.hpp"

namespace colocate::storage {
namespace {

using testing::AddWorkbench;
using testing::Spec;
using testing::TempDir;

const std::vector<std::string> kHostileButValid = {
    "Robert'); DROP TABLE users; --",
    "'; DROP TABLE results; SELECT '",
    "\"double\" and 'single' quotes",
    "back\\slash and %percent_underscore",
    "caf\xC3\xA9 \xE6\x97\xA5\xE6\x9C\xAC \xF0\x9F\x91\x81 eye",  // é, 日本, an emoji
    "?1 ?2 :name @x $y",                                          // parameter syntax
    std::string(kMaxNameBytes, 'n'),                              // exactly at the limit
};

std::string Binary(int seed) {
  std::string s;
  for (int i = 1; i < 256; ++i) s.push_back(static_cast<char>((i * 37 + seed) % 255 + 1));
  return s;  // every byte 1..255, no NUL, not valid UTF-8
}

template <typename F>
std::string InvalidArgumentOf(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

class HostileStringsTest : public ::testing::Test {
 protected:
  void SetUp() override { AddWorkbench(store_); }
  TempDir dir_;
  std::string path_ = dir_.File("hostile.db");
  Store store_{path_};
};

TEST_F(HostileStringsTest, ValidButHostileTextRoundTripsVerbatim) {
  for (std::size_t i = 0; i < kHostileButValid.size(); ++i) {
    const std::string& text = kHostileButValid[i];
    auto spec = Spec("session-" + std::to_string(i), MeasurementKind::kTouch, "tracker-1");
    spec.user = text;
    spec.application = text;
    spec.client = text;
    store_.OpenSession(spec);
    ResultRecord r;
    r.slot.kind = ResultKind::kTouch;
    r.slot.scope = Scope::kUserApplication;
    r.slot.user = text;
    r.slot.application = text;
    r.estimate = {{"note", text}, {text, 1.0}};
    r.requested_by = text;
    r.status_reason = text + "\n\ttabs and newlines are fine in free text";
    r.source_sessions = {spec.name};
    r.status = ResultStatus::kActive;
    const auto id = store_.StoreResult(r, text);
    store_.Activate(id, text, text);

    Reader reader(path_);
    const auto back = reader.GetResult(id);
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(back->slot.user, text);
    EXPECT_EQ(back->slot.application, text);
    EXPECT_EQ(back->estimate["note"], text);
    EXPECT_EQ(back->estimate[text], 1.0);
    EXPECT_EQ(back->requested_by, text);
    EXPECT_EQ(back->status_reason, r.status_reason);
    EXPECT_EQ(back->source_sessions, std::vector<std::string>{spec.name});
    const auto session = reader.FindSession(spec.name);
    ASSERT_TRUE(session.has_value());
    EXPECT_EQ(session->spec.client, text);
    EXPECT_EQ(reader.AuditLog(id).front().actor, text);
    const Profile profile = reader.ActiveProfile({text, text, std::nullopt});
    ASSERT_EQ(profile.entries.size(), 1u);
    EXPECT_EQ(profile.entries[0].result.id, id);
  }
  // The tables the injections name are all still there and intact.
  const CheckReport report = CheckDatabase(path_);
  EXPECT_TRUE(report.ok());
  EXPECT_EQ(report.row_counts.at("users"), static_cast<std::int64_t>(kHostileButValid.size()));
  EXPECT_EQ(report.row_counts.at("results"), static_cast<std::int64_t>(kHostileButValid.size()));
}

TEST_F(HostileStringsTest, BinaryControlAndHugeNamesAreRefusedNamingTheField) {
  const std::string megabyte(1 << 20, 'm');
  auto spec = Spec("s", MeasurementKind::kTouch, "tracker-1");
  spec.user = Binary(1);
  EXPECT_NE(InvalidArgumentOf([&] { store_.OpenSession(spec); }).find("user: not valid UTF-8"),
            std::string::npos);
  spec.user = megabyte;
  EXPECT_NE(InvalidArgumentOf([&] {
              store_.OpenSession(spec);
            }).find("user: 1048576 bytes exceeds the limit of 1024"),
            std::string::npos);
  spec.user = std::string("nul\0inside", 10);
  EXPECT_NE(InvalidArgumentOf([&] { store_.OpenSession(spec); }).find("control character 0"),
            std::string::npos);
  spec.user = "line\nbreak";
  EXPECT_NE(InvalidArgumentOf([&] { store_.OpenSession(spec); }).find("user: control character"),
            std::string::npos);
  spec.user = std::nullopt;
  spec.name = megabyte;
  EXPECT_NE(InvalidArgumentOf([&] { store_.OpenSession(spec); }).find("session: 1048576 bytes"),
            std::string::npos);
  EXPECT_NE(InvalidArgumentOf([&] { store_.AddApplication(Binary(2)); }).find("application"),
            std::string::npos);
  EXPECT_NE(InvalidArgumentOf([&] { store_.AddWorkbench(""); }).find("workbench: empty name"),
            std::string::npos);

  ResultRecord r;
  r.slot.kind = ResultKind::kTouch;
  r.slot.scope = Scope::kUser;
  r.slot.user = "alice";
  r.requested_by = "server";
  r.estimate = {{"note", Binary(3)}};
  EXPECT_NE(InvalidArgumentOf([&] {
              store_.StoreResult(r, "server");
            }).find("result.estimate: cannot be stored as JSON"),
            std::string::npos);
  r.estimate = {{"note", "fine"}};
  r.status_reason = megabyte;
  EXPECT_NE(InvalidArgumentOf([&] {
              store_.StoreResult(r, "server");
            }).find("result.status_reason: 1048576 bytes exceeds"),
            std::string::npos);
  // Large JSON payloads are data, not names: a 1 MB string in the estimate is kept verbatim.
  r.status_reason.clear();
  r.estimate = {{"note", megabyte}};
  const auto id = store_.StoreResult(r, "server");
  Reader reader(path_);
  EXPECT_EQ(reader.GetResult(id)->estimate["note"], megabyte);
  EXPECT_EQ(reader.Users(), std::vector<std::string>{"alice"});  // nothing else got in
}

}  // namespace
}  // namespace colocate::storage
