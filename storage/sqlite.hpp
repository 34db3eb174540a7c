#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

// A thin RAII layer over the SQLite C API used inside storage/ only. Every failure throws
// StorageError naming the file, what was being done and SQLite's message; constraint failures
// caused by caller input are turned into std::invalid_argument by the callers that expect them.
namespace colocate::storage {

// One SQLite connection. Not copyable; used by one thread at a time.
class Connection {
 public:
  enum class Mode { kReadWriteCreate, kReadWrite, kReadOnly };

  // Opens the file and applies the per-connection settings: foreign keys on, busy timeout,
  // extended result codes, defensive mode (no writable_schema tricks), untrusted schema.
  Connection(const std::string& path, Mode mode, int busy_timeout_ms);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  // Runs constant SQL text (schema, pragmas). Never pass text built from values: values go
  // through Statement::Bind.
  void Execute(const char* sql, const char* context);
  // Runs a constant pragma or query returning one integer (first column of the first row).
  std::int64_t QueryInt(const char* sql, const char* context);

  // Resets every statement of this connection that is still mid-step, so no statement keeps an
  // implicit read transaction (a stale snapshot) open after a query read only its first row.
  void ResetStatements();

  [[noreturn]] void Fail(int code, const std::string& context) const;
  std::int64_t LastInsertId() const;
  // The virtual machine steps run so far by the statements this connection holds prepared
  // (sqlite3_stmt_status SQLITE_STMTSTATUS_VM_STEP, summed): the work its queries did,
  // independent of the machine's speed (a query scanning a session's rows grows with them).
  std::int64_t VmSteps() const;
  int Changes() const;
  sqlite3* handle() const { return db_; }
  const std::string& path() const { return path_; }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
};

// A prepared statement bound to a connection. Parameters are 1-based, columns 0-based.
class Statement {
 public:
  Statement(Connection& connection, const char* sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int index, std::int64_t value);
  Statement& Bind(int index, double value);
  Statement& Bind(int index, std::string_view text);
  Statement& BindNull(int index);
  Statement& Bind(int index, const std::optional<std::string>& text);
  Statement& Bind(int index, const std::optional<std::int64_t>& value);

  // Steps once: true when a row is available, false when done (the statement is then reset,
  // keeping its bindings). Throws on error.
  bool Step();
  // Steps to completion, for statements without rows. Returns the result code
  // (SQLITE_DONE, or SQLITE_CONSTRAINT_* when `allow_constraint`).
  int Run(bool allow_constraint = false);
  // Resets the statement and clears its bindings for the next use.
  void Reset();

  bool IsNull(int column) const;
  std::int64_t Int(int column) const;
  double Real(int column) const;
  std::string Text(int column) const;
  std::optional<std::int64_t> OptionalInt(int column) const;
  std::optional<std::string> OptionalText(int column) const;

 private:
  Connection& connection_;
  sqlite3_stmt* stmt_ = nullptr;
  const char* sql_;
};

// BEGIN IMMEDIATE (a write transaction taken at once, so it cannot fail half-way on a lock
// upgrade) or BEGIN (deferred, for readers); rolled back on destruction unless committed.
class Transaction {
 public:
  enum class Kind { kImmediate, kDeferred };
  Transaction(Connection& connection, Kind kind);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  // COMMIT; with synchronous=FULL in WAL mode it returns after the WAL is on disk.
  void Commit();

 private:
  Connection& connection_;
  bool open_ = true;
};

}  // namespace colocate::storage
