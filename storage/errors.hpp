#pragma once

#include <stdexcept>
#include <string>

namespace colocate::storage {

// A failure of the database itself rather than of the caller's input: the file is not an SQLite
// database, is corrupt, belongs to another program, has a schema newer than this program knows,
// or an I/O error occurred. The message names the file and the reason. Bad input from the caller
// (NaN, an unknown user, a name that is too long) is std::invalid_argument instead.
class StorageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A request whose (requester, request_id, service) is already recorded (RequestMark): it was
// served before, so the change is not made again. The caller answers from the record.
class DuplicateRequestError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace colocate::storage
