#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "storage/measurements.hpp"
#include "storage/sqlite.hpp"

// Internal to storage/: how each measurement kind maps to its table's columns. A row is
// (session_id, seq, recorded_us, ints..., text?, reals...) in the order of the column names.
namespace colocate::storage::detail {

// The typed columns of one measurement, in table order after (session_id, seq, recorded_us).
// Fixed capacity (no allocation per ingested sample): at most 3 integers, 1 text, 32 reals.
struct MeasurementRow {
  std::array<std::int64_t, 3> ints{};
  std::size_t int_count = 0;
  std::string text;  // the eye ("left"/"right"): short enough for the small-string buffer
  bool has_text = false;
  std::array<double, 32> reals{};
  std::size_t real_count = 0;

  void AddInt(std::int64_t v) { ints.at(int_count++) = v; }
  void AddReal(double v) { reals.at(real_count++) = v; }
  void SetText(std::string v) {
    text = std::move(v);
    has_text = true;
  }
  bool operator==(const MeasurementRow& o) const {
    if (int_count != o.int_count || real_count != o.real_count || has_text != o.has_text ||
        text != o.text) {
      return false;
    }
    for (std::size_t i = 0; i < int_count; ++i) {
      if (ints[i] != o.ints[i]) return false;
    }
    for (std::size_t i = 0; i < real_count; ++i) {
      if (reals[i] != o.reals[i]) return false;
    }
    return true;
  }
};

// The SQL and column names of one measurement table (constant text; values are bound).
struct MeasurementTable {
  const char* table;
  const char* insert_sql;          // ... ON CONFLICT DO NOTHING
  const char* select_one_sql;      // ?1 session_id, ?2 seq
  const char* select_session_sql;  // ?1 session_id, ordered by seq
  const char* count_sql;           // ?1 session_id: count(*), max(seq); O(rows)
  const char* max_seq_sql;         // ?1 session_id: max(seq); O(log rows) by the primary key
  std::vector<const char*> int_columns;
  std::vector<const char*> text_columns;
  std::vector<const char*> real_columns;
};

const MeasurementTable& TableOf(MeasurementKind kind);

MeasurementRow ToRow(const Measurement& m);
Measurement FromRow(MeasurementKind kind, const MeasurementRow& row);

// Binds a full row (parameters 1..) for the insert statement.
void BindRow(Statement& statement, const Sample& sample, const MeasurementRow& row);
// Reads the typed columns of a row selected by select_one/select_session, starting at column
// `first` (after session_id, seq, recorded_us).
MeasurementRow ReadRow(const Statement& statement, MeasurementKind kind, int first);

// Names the first column whose value differs, with both values, for conflict messages.
std::string DescribeDifference(MeasurementKind kind, const MeasurementRow& stored,
                               const MeasurementRow& received);

}  // namespace colocate::storage::detail
