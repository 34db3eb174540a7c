// libFuzzer target: the CSV reader and the table readers of the measurement files that take a
// parsed table (poses, alignments, touches, projector grids, tracker link samples, raw link
// readings, tracker poses). Not reached: the PHANToM grid samples and the screen corners, whose
// readers take a path or the screen's size. The readers refuse with std::exception
// (invalid_argument, runtime_error), which the commands report as exit 1.
#include <cstdint>
#include <string>

#include "clients/io/csv_table.hpp"
#include "clients/io/registration/registration_csv.hpp"
#include "clients/io/tracker/tracker_files.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace colocate;
  fuzz::Refusable([&] {
    const io::CsvTable table = io::CsvTable::Parse(fuzz::Text(data, size), "fuzz.csv");
    fuzz::Refusable([&] { io::ReadPoses(table); });
    fuzz::Refusable([&] { io::ReadAlignments(table); });
    fuzz::Refusable([&] { io::ReadTouches(table); });
    fuzz::Refusable([&] { io::ReadGrid(table); });
    fuzz::Refusable([&] { io::ReadLinkSamples(table); });
    fuzz::Refusable([&] { io::ReadRawLinkSamples(table); });
    fuzz::Refusable([&] { io::ReadTrackerPoses(table); });
  });
  return 0;
}
