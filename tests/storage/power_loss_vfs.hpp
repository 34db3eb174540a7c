#pragma once

// A test VFS for SQLite that models power loss, as SQLite's own crash tests do: it passes every
// call to the real ("unix") VFS, and remembers what each write and truncation replaced until the
// file is synced. PowerLoss() then drops every write not yet synced — the file on disk goes back
// to its contents at its last xSync — and makes every later write, sync and delete of the dying
// process a no-op. A SIGKILL cannot show this: the page cache survives a killed process, so
// data that was written but never fsync'ed still reads back.
//
// Usage (one at a time per process): PowerLossVfs vfs; (it registers itself as the default VFS);
// open connections, write, then vfs.PowerLoss(); close every connection; vfs.Revert(); destroy
// it (the default VFS is restored); reopen and check what survived.
#include <sqlite3.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace colocate::storage::testing {

class PowerLossVfs {
 public:
  PowerLossVfs();
  ~PowerLossVfs();
  PowerLossVfs(const PowerLossVfs&) = delete;
  PowerLossVfs& operator=(const PowerLossVfs&) = delete;

  // The power goes: from now on writes, truncations, syncs and deletes do nothing.
  void PowerLoss();
  // After every connection is closed: puts each file back to its contents at its last sync.
  // Returns the number of unsynced writes and truncations undone.
  std::size_t Revert();

  std::size_t syncs() const;
  std::size_t writes() const;

  // Called by the VFS's methods (public for the C callbacks in power_loss_vfs.cpp).
  struct Undo {
    std::int64_t offset = 0;
    std::string old_bytes;      // what was there (within the old size)
    std::int64_t old_size = 0;  // the file's size before the change
  };
  void RecordChange(const std::string& path, Undo undo);
  void Synced(const std::string& path);
  bool lost() const;
  sqlite3_vfs* real() const { return real_; }

 private:
  mutable std::mutex mutex_;
  sqlite3_vfs vfs_{};
  sqlite3_vfs* real_ = nullptr;
  bool lost_ = false;
  std::size_t syncs_ = 0;
  std::size_t writes_ = 0;
  std::map<std::string, std::vector<Undo>> unsynced_;
};

}  // namespace colocate::storage::testing
