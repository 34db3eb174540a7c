#include "clients/io/csv_table.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <functional>

#include "clients/io/json_file.hpp"

namespace colocate::io {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(CsvTableTest, FindsColumnsByNameInAnyOrderAndIgnoresOthers) {
  const CsvTable t = CsvTable::Parse("# comment\nb, a ,extra\n2,1,x\n\n4,3,y\n", "T.csv");
  ASSERT_EQ(t.row_count(), 2u);
  EXPECT_EQ(t.Number(0, "a"), 1.0);
  EXPECT_EQ(t.Number(1, "b"), 4.0);
  EXPECT_EQ(t.Text(1, "extra"), "y");
  EXPECT_EQ(t.LineNumber(1), 5u);  // blank and comment lines still count
  EXPECT_TRUE(t.HasColumn("a"));
  EXPECT_FALSE(t.HasColumn("c"));
}

// What spreadsheet programs and old editors write: a UTF-8 byte-order mark before the header,
// CR LF or lone CR (old Mac) line ends. Read as the same table, line numbers as an editor shows.
TEST(CsvTableTest, AByteOrderMarkAndEveryLineEndReadAsTheSameTable) {
  for (const char* text : {"\xEF\xBB\xBFqw,qx\n1,2\n\n3,4\n", "qw,qx\r\n1,2\r\n\r\n3,4\r\n",
                           "\xEF\xBB\xBFqw,qx\r1,2\r\r3,4\r", "qw,qx\r1,2\n\r\n3,4"}) {
    const CsvTable t = CsvTable::Parse(text, "T.csv");
    ASSERT_TRUE(t.HasColumn("qw")) << "the first column keeps its name";
    ASSERT_EQ(t.row_count(), 2u);
    EXPECT_EQ(t.Number(0, "qw"), 1.0);
    EXPECT_EQ(t.Number(1, "qx"), 4.0);
    EXPECT_EQ(t.LineNumber(1), 4u);
  }
}

TEST(CsvTableTest, ErrorsNameTheSourceLineAndColumn) {
  EXPECT_EQ(ErrorOf([] { CsvTable::Parse("a,b\n1,2,3\n", "T.csv"); }),
            "T.csv line 2: 3 columns, the header has 2");
  const CsvTable t = CsvTable::Parse("a,b\n1,nan\n1,2x\n,3\n1e999,1\n", "T.csv");
  EXPECT_EQ(ErrorOf([&] { t.Number(0, "b"); }),
            "T.csv line 2, column 'b': 'nan' is not a finite number");
  EXPECT_EQ(ErrorOf([&] { t.Number(1, "b"); }), "T.csv line 3, column 'b': '2x' is not a number");
  EXPECT_EQ(ErrorOf([&] { t.Number(2, "a"); }), "T.csv line 4, column 'a': empty cell");
  EXPECT_EQ(ErrorOf([&] { t.Number(3, "a"); }),
            "T.csv line 5, column 'a': '1e999' is too large to represent (its magnitude is "
            "above 1.8e308)");
  EXPECT_EQ(ErrorOf([&] { t.Number(0, "zz"); }), "T.csv: missing column 'zz'");
  EXPECT_EQ(ErrorOf([&] {
              t.RequireColumns({"a", "x", "y"});
            }),
            "T.csv: missing column(s) 'x', 'y'");
  EXPECT_NE(ErrorOf([] { CsvTable::Parse("a,a\n", "T.csv"); }).find("twice"), std::string::npos);
  EXPECT_NE(ErrorOf([] { CsvTable::Parse("\n# only a comment\n", "T.csv"); }).find("no header"),
            std::string::npos);
  // Only decimal forms: a hexadecimal cell is not silently read as 16.
  const CsvTable hex = CsvTable::Parse("a\n0x10\n+2.5\n", "H.csv");
  EXPECT_EQ(ErrorOf([&] { hex.Number(0, "a"); }),
            "H.csv line 2, column 'a': '0x10' is not a number");
  EXPECT_EQ(hex.Number(1, "a"), 2.5);
  const CsvTable ints = CsvTable::Parse("g\n1.5\n", "G.csv");
  EXPECT_NE(ErrorOf([&] { ints.Integer(0, "g"); }).find("not an integer"), std::string::npos);
}

TEST(CsvTableTest, WriterRoundTripsDoublesExactly) {
  CsvWriter w({"x", "y"});
  const double third = 1.0 / 3.0, tiny = 1e-300;
  w.AddRow({third, tiny});
  EXPECT_THROW(w.AddRow({1.0}), std::invalid_argument);
  const CsvTable t = CsvTable::Parse(w.ToString(), "W");
  EXPECT_EQ(t.Number(0, "x"), third);
  EXPECT_EQ(t.Number(0, "y"), tiny);
  EXPECT_EQ(FormatNumber(0.5), "0.5");
}

TEST(CsvTableTest, WritesAtomicallyAndReportsUnwritablePaths) {
  const std::string path = std::string(::testing::TempDir()) + "csv_table_test.csv";
  CsvWriter w({"a"});
  w.AddRow({1.0});
  w.WriteFile(path);
  EXPECT_EQ(ReadWholeFile(path), "a\n1\n");
  EXPECT_NE(ErrorOf([&] { w.WriteFile("/nonexistent-dir/x.csv"); }).find("cannot write"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ReadWholeFile("/nonexistent-dir/x.csv"); }).find("cannot open"),
            std::string::npos);
}

// Issue 13: `--out /dev/null` replaced the device with a regular file. A target that is not a
// regular file is written directly (shown with a pipe, which a test may create safely); a link
// keeps being a link; a directory is refused; no temporary file is left behind.
TEST(CsvTableTest, NeverRenamesOverADeviceALinkOrADirectory) {
  const std::string dir = std::string(::testing::TempDir()) + "atomic_" + std::to_string(getpid());
  ASSERT_EQ(::mkdir(dir.c_str(), 0755), 0);
  const std::string fifo = dir + "/pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  // Held open read-write (Linux allows it without a peer), non-blocking: the write cannot block,
  // and a writer that renamed over the pipe leaves nothing to read instead of hanging the test.
  const int held = ::open(fifo.c_str(), O_RDWR | O_NONBLOCK);
  ASSERT_GE(held, 0);
  WriteFileAtomically(fifo, "through the pipe\n");
  char buffer[64] = {};
  const ssize_t got = ::read(held, buffer, sizeof buffer);
  ::close(held);
  const std::string received = got > 0 ? std::string(buffer, static_cast<std::size_t>(got)) : "";
  struct stat info {};
  ASSERT_EQ(::lstat(fifo.c_str(), &info), 0);
  EXPECT_TRUE(S_ISFIFO(info.st_mode)) << "the pipe was replaced";
  EXPECT_EQ(received, "through the pipe\n");

  const std::string file = dir + "/real.csv", link = dir + "/link.csv";
  WriteFileAtomically(file, "old\n");
  ASSERT_EQ(::symlink(file.c_str(), link.c_str()), 0);
  WriteFileAtomically(link, "new\n");
  ASSERT_EQ(::lstat(link.c_str(), &info), 0);
  EXPECT_TRUE(S_ISLNK(info.st_mode)) << "the link was replaced";
  EXPECT_EQ(ReadWholeFile(file), "new\n");

  // A file keeps its permissions when rewritten.
  ASSERT_EQ(::chmod(file.c_str(), 0640), 0);
  WriteFileAtomically(file, "again\n");
  ASSERT_EQ(::stat(file.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 07777, 0640u);
  // The process's own streams (/dev/stdout, /dev/fd/N) are written to as they are: a file
  // opened for appending (>> log.csv) keeps what it had.
  const std::string log = dir + "/log.csv";
  WriteFileAtomically(log, "old\n");
  const int appending = ::open(log.c_str(), O_WRONLY | O_APPEND);
  ASSERT_GE(appending, 0);
  WriteFileAtomically("/dev/fd/" + std::to_string(appending), "new\n");
  ::close(appending);
  EXPECT_EQ(ReadWholeFile(log), "old\nnew\n");

  EXPECT_NE(ErrorOf([&] { WriteFileAtomically(dir, "x"); }).find(": a directory"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadWholeFile(dir); }).find(": a directory"), std::string::npos);
  // Only the files written are there: no temporary left over.
  std::size_t entries = 0;
  for (const char* name : {"/pipe", "/real.csv", "/link.csv", "/log.csv"}) {
    entries += ::access((dir + name).c_str(), F_OK) == 0 ? 1 : 0;
  }
  EXPECT_EQ(entries, 4u);
  EXPECT_EQ(std::system(("test $(ls -A " + dir + " | wc -l) -eq 4").c_str()), 0);
}

// Issue 13: inputs that are not what they should be are refused quickly and say what was wrong.
TEST(CsvTableTest, BoundsAndMessagesForWrongInputs) {
  // (A 1 MiB bound for the test; the default is kMaxInputBytes.)
  EXPECT_NE(ErrorOf([] { ReadWholeFile("/dev/zero", 1u << 20); }).find("more than an input may be"),
            std::string::npos);
  std::string wide;
  for (int i = 0; i < 200000; ++i) wide += (i ? ",c" : "c") + std::to_string(i);
  EXPECT_NE(ErrorOf([&] { CsvTable::Parse(wide, "W"); }).find("longer than a line may be"),
            std::string::npos);
  std::string many;
  for (int i = 0; i < 2000; ++i) many += (i ? ",c" : "c") + std::to_string(i);
  EXPECT_NE(
      ErrorOf([&] { CsvTable::Parse(many, "W"); }).find("header of 2000 columns (at most 1024)"),
      std::string::npos);
  const CsvTable t = CsvTable::Parse("x,y,z\n1e-400,1e400," + std::string(10000, '7') + "q\n", "N");
  EXPECT_NE(ErrorOf([&] { t.Number(0, "x"); }).find("'1e-400' is too small to represent"),
            std::string::npos)
      << ErrorOf([&] { t.Number(0, "x"); });
  EXPECT_NE(ErrorOf([&] { t.Number(0, "y"); }).find("'1e400' is too large to represent"),
            std::string::npos);
  const std::string long_cell = ErrorOf([&] { t.Number(0, "z"); });
  EXPECT_NE(long_cell.find("...' (10001 bytes) is not a number"), std::string::npos) << long_cell;
  EXPECT_LT(long_cell.size(), 200u);  // not echoed whole
}

TEST(JsonFileTest, NumberOverflowIsAnErrorNamingTheFile) {
  const std::string path = std::string(::testing::TempDir()) + "overflow.json";
  { std::ofstream(path) << R"({"x": 1e999})"; }
  const std::string error = ErrorOf([&] { ReadJsonFile(path); });
  EXPECT_EQ(error.rfind(path + ": not valid JSON", 0), 0u) << error;
}

}  // namespace
}  // namespace colocate::io
