#include "tests/storage/power_loss_vfs.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <new>
#include <stdexcept>

namespace colocate::storage::testing {
namespace {

// One open file: our methods in front, the real file's state behind it in the same allocation.
struct ShimFile {
  sqlite3_file base;
  PowerLossVfs* owner;
  std::string* path;  // null for files without a name (temporary files): not tracked
  sqlite3_file* real;
};

ShimFile* Shim(sqlite3_file* f) { return reinterpret_cast<ShimFile*>(f); }
const sqlite3_io_methods* Real(sqlite3_file* f) { return Shim(f)->real->pMethods; }

int Close(sqlite3_file* f) {
  ShimFile* s = Shim(f);
  const int rc = s->real->pMethods ? s->real->pMethods->xClose(s->real) : SQLITE_OK;
  delete s->path;
  s->path = nullptr;
  return rc;
}

int Read(sqlite3_file* f, void* buffer, int amount, sqlite3_int64 offset) {
  return Real(f)->xRead(Shim(f)->real, buffer, amount, offset);
}

// What [offset, offset + amount) holds now (the part within the file), and the file's size.
int Snapshot(ShimFile* s, sqlite3_int64 offset, sqlite3_int64 amount, PowerLossVfs::Undo* undo) {
  sqlite3_int64 size = 0;
  if (int rc = s->real->pMethods->xFileSize(s->real, &size); rc != SQLITE_OK) return rc;
  undo->offset = offset;
  undo->old_size = size;
  const sqlite3_int64 within = std::max<sqlite3_int64>(0, std::min(amount, size - offset));
  undo->old_bytes.assign(static_cast<std::size_t>(within), '\0');
  if (within > 0) {
    const int rc =
        s->real->pMethods->xRead(s->real, undo->old_bytes.data(), static_cast<int>(within), offset);
    if (rc != SQLITE_OK && rc != SQLITE_IOERR_SHORT_READ) return rc;
  }
  return SQLITE_OK;
}

int Write(sqlite3_file* f, const void* buffer, int amount, sqlite3_int64 offset) {
  ShimFile* s = Shim(f);
  if (s->owner->lost()) return SQLITE_OK;  // the machine is off
  if (s->path) {
    PowerLossVfs::Undo undo;
    if (int rc = Snapshot(s, offset, amount, &undo); rc != SQLITE_OK) return rc;
    s->owner->RecordChange(*s->path, std::move(undo));
  }
  return Real(f)->xWrite(s->real, buffer, amount, offset);
}

int Truncate(sqlite3_file* f, sqlite3_int64 size) {
  ShimFile* s = Shim(f);
  if (s->owner->lost()) return SQLITE_OK;
  if (s->path) {
    PowerLossVfs::Undo undo;
    sqlite3_int64 old_size = 0;
    if (int rc = s->real->pMethods->xFileSize(s->real, &old_size); rc != SQLITE_OK) return rc;
    if (int rc = Snapshot(s, size, std::max<sqlite3_int64>(0, old_size - size), &undo);
        rc != SQLITE_OK) {
      return rc;
    }
    s->owner->RecordChange(*s->path, std::move(undo));
  }
  return Real(f)->xTruncate(s->real, size);
}

int Sync(sqlite3_file* f, int flags) {
  ShimFile* s = Shim(f);
  if (s->owner->lost()) return SQLITE_OK;
  const int rc = Real(f)->xSync(s->real, flags);
  if (rc == SQLITE_OK && s->path) s->owner->Synced(*s->path);
  return rc;
}

int FileSize(sqlite3_file* f, sqlite3_int64* size) {
  return Real(f)->xFileSize(Shim(f)->real, size);
}
int Lock(sqlite3_file* f, int level) { return Real(f)->xLock(Shim(f)->real, level); }
int Unlock(sqlite3_file* f, int level) { return Real(f)->xUnlock(Shim(f)->real, level); }
int CheckReservedLock(sqlite3_file* f, int* out) {
  return Real(f)->xCheckReservedLock(Shim(f)->real, out);
}
int FileControl(sqlite3_file* f, int op, void* arg) {
  return Real(f)->xFileControl(Shim(f)->real, op, arg);
}
int SectorSize(sqlite3_file* f) { return Real(f)->xSectorSize(Shim(f)->real); }
int DeviceCharacteristics(sqlite3_file* f) {
  // Claim nothing beyond what the real file does: SQLite must not skip a sync on our account.
  return Real(f)->xDeviceCharacteristics(Shim(f)->real);
}
int ShmMap(sqlite3_file* f, int region, int size, int extend, void volatile** out) {
  return Real(f)->xShmMap(Shim(f)->real, region, size, extend, out);
}
int ShmLock(sqlite3_file* f, int offset, int n, int flags) {
  return Real(f)->xShmLock(Shim(f)->real, offset, n, flags);
}
void ShmBarrier(sqlite3_file* f) { Real(f)->xShmBarrier(Shim(f)->real); }
int ShmUnmap(sqlite3_file* f, int delete_flag) {
  return Real(f)->xShmUnmap(Shim(f)->real, delete_flag);
}

const sqlite3_io_methods kMethods = {2,
                                     Close,
                                     Read,
                                     Write,
                                     Truncate,
                                     Sync,
                                     FileSize,
                                     Lock,
                                     Unlock,
                                     CheckReservedLock,
                                     FileControl,
                                     SectorSize,
                                     DeviceCharacteristics,
                                     ShmMap,
                                     ShmLock,
                                     ShmBarrier,
                                     ShmUnmap,
                                     nullptr,
                                     nullptr};

PowerLossVfs* Owner(sqlite3_vfs* vfs) { return static_cast<PowerLossVfs*>(vfs->pAppData); }

int Open(sqlite3_vfs* vfs, const char* name, sqlite3_file* file, int flags, int* out_flags) {
  PowerLossVfs* owner = Owner(vfs);
  ShimFile* s = Shim(file);
  s->base.pMethods = nullptr;
  s->owner = owner;
  s->path = name ? new std::string(name) : nullptr;
  s->real = reinterpret_cast<sqlite3_file*>(s + 1);
  const int rc = owner->real()->xOpen(owner->real(), name, s->real, flags, out_flags);
  if (rc != SQLITE_OK) {
    delete s->path;
    s->path = nullptr;
    return rc;
  }
  s->base.pMethods = &kMethods;
  return SQLITE_OK;
}

int Delete(sqlite3_vfs* vfs, const char* name, int sync_dir) {
  if (Owner(vfs)->lost()) return SQLITE_OK;
  return Owner(vfs)->real()->xDelete(Owner(vfs)->real(), name, sync_dir);
}
int Access(sqlite3_vfs* vfs, const char* name, int flags, int* out) {
  return Owner(vfs)->real()->xAccess(Owner(vfs)->real(), name, flags, out);
}
int FullPathname(sqlite3_vfs* vfs, const char* name, int n, char* out) {
  return Owner(vfs)->real()->xFullPathname(Owner(vfs)->real(), name, n, out);
}
void* DlOpen(sqlite3_vfs* vfs, const char* name) {
  return Owner(vfs)->real()->xDlOpen(Owner(vfs)->real(), name);
}
void DlError(sqlite3_vfs* vfs, int n, char* out) {
  Owner(vfs)->real()->xDlError(Owner(vfs)->real(), n, out);
}
void (*DlSym(sqlite3_vfs* vfs, void* handle, const char* symbol))(void) {
  return Owner(vfs)->real()->xDlSym(Owner(vfs)->real(), handle, symbol);
}
void DlClose(sqlite3_vfs* vfs, void* handle) {
  Owner(vfs)->real()->xDlClose(Owner(vfs)->real(), handle);
}
int Randomness(sqlite3_vfs* vfs, int n, char* out) {
  return Owner(vfs)->real()->xRandomness(Owner(vfs)->real(), n, out);
}
int Sleep(sqlite3_vfs* vfs, int us) { return Owner(vfs)->real()->xSleep(Owner(vfs)->real(), us); }
int CurrentTime(sqlite3_vfs* vfs, double* out) {
  return Owner(vfs)->real()->xCurrentTime(Owner(vfs)->real(), out);
}
int GetLastError(sqlite3_vfs* vfs, int n, char* out) {
  return Owner(vfs)->real()->xGetLastError(Owner(vfs)->real(), n, out);
}
int CurrentTimeInt64(sqlite3_vfs* vfs, sqlite3_int64* out) {
  return Owner(vfs)->real()->xCurrentTimeInt64(Owner(vfs)->real(), out);
}

}  // namespace

PowerLossVfs::PowerLossVfs() : real_(sqlite3_vfs_find(nullptr)) {
  if (real_ == nullptr) throw std::runtime_error("no default SQLite VFS");
  vfs_.iVersion = 2;
  vfs_.szOsFile = static_cast<int>(sizeof(ShimFile)) + real_->szOsFile;
  vfs_.mxPathname = real_->mxPathname;
  vfs_.zName = "colocate-power-loss";
  vfs_.pAppData = this;
  vfs_.xOpen = Open;
  vfs_.xDelete = Delete;
  vfs_.xAccess = Access;
  vfs_.xFullPathname = FullPathname;
  vfs_.xDlOpen = DlOpen;
  vfs_.xDlError = DlError;
  vfs_.xDlSym = DlSym;
  vfs_.xDlClose = DlClose;
  vfs_.xRandomness = Randomness;
  vfs_.xSleep = Sleep;
  vfs_.xCurrentTime = CurrentTime;
  vfs_.xGetLastError = GetLastError;
  vfs_.xCurrentTimeInt64 = CurrentTimeInt64;
  if (sqlite3_vfs_register(&vfs_, /*makeDflt=*/1) != SQLITE_OK) {
    throw std::runtime_error("registering the power-loss VFS failed");
  }
}

PowerLossVfs::~PowerLossVfs() {
  sqlite3_vfs_unregister(&vfs_);
  sqlite3_vfs_register(real_, /*makeDflt=*/1);
}

void PowerLossVfs::PowerLoss() {
  std::lock_guard<std::mutex> lock(mutex_);
  lost_ = true;
}

bool PowerLossVfs::lost() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return lost_;
}

std::size_t PowerLossVfs::syncs() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return syncs_;
}

std::size_t PowerLossVfs::writes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return writes_;
}

void PowerLossVfs::RecordChange(const std::string& path, Undo undo) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++writes_;
  unsynced_[path].push_back(std::move(undo));
}

void PowerLossVfs::Synced(const std::string& path) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++syncs_;
  unsynced_[path].clear();  // fsync is per file: every earlier write of it is on disk now
}

std::size_t PowerLossVfs::Revert() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t undone = 0;
  for (auto& [path, changes] : unsynced_) {
    if (changes.empty()) continue;
    const int fd = ::open(path.c_str(), O_RDWR);
    if (fd < 0) continue;  // never reached the disk at all
    for (auto it = changes.rbegin(); it != changes.rend(); ++it) {
      if (!it->old_bytes.empty() &&
          ::pwrite(fd, it->old_bytes.data(), it->old_bytes.size(), it->offset) < 0) {
        ::close(fd);
        throw std::runtime_error("reverting " + path + " failed");
      }
      if (::ftruncate(fd, it->old_size) != 0) {
        ::close(fd);
        throw std::runtime_error("truncating " + path + " failed");
      }
      ++undone;
    }
    ::close(fd);
    changes.clear();
  }
  return undone;
}

}  // namespace colocate::storage::testing
