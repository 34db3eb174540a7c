#pragma once

// The world stage's hold journal: a world sample takes three holds (origin, x axis, y axis) and
// only the third is recorded on the server (as one WorldPoints), so the first two are written
// here as they are taken, each synced to the disk before the guidance moves on: a cut between
// holds (the process killed, the arm's stream lost) loses none, and the resumed session
// continues from the holds of its next sample.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace colocate::cli {

// The default journal of a session: colocate-acquire-<session>.world-holds.csv in the current
// directory (characters other than letters, digits, '-', '_' and '.' of the name made '_').
std::string DefaultWorldJournal(const std::string& session);

// Appends hold `hold` (0: origin, 1: x axis) of the sample numbered `seq`, and syncs the file
// (a header first when the file is new or empty). Throws std::runtime_error naming the path
// when it cannot be written or synced.
void AppendWorldHold(const std::string& path, std::int64_t seq, int hold,
                     const std::array<double, 6>& psi_rad);

// The holds journaled for sample `seq`, in hold order from 0 (a gap ends them); none when the
// file does not exist. Throws std::runtime_error naming the file, row and column of a bad row.
std::vector<std::array<double, 6>> RestoreWorldHolds(const std::string& path, std::int64_t seq);

}  // namespace colocate::cli
