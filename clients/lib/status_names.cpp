#include "clients/lib/status_names.hpp"

namespace colocate::client {
namespace {

template <std::size_t N>
const char* NameOf(const char* const (&names)[N], int value) {
  return value >= 0 && static_cast<std::size_t>(value) < N ? names[value] : "unknown";
}

}  // namespace

const char* StatusName(StatusCode status) {
  static const char* const kNames[] = {"ok",
                                       "invalid-argument",
                                       "not-found",
                                       "degenerate-data",
                                       "validation-failed",
                                       "conflict",
                                       "busy",
                                       "internal-error",
                                       "not-authorized"};
  return NameOf(kNames, static_cast<int>(status));
}

const char* LifecycleName(LifecycleCode lifecycle) {
  static const char* const kNames[] = {"candidate", "active", "retired"};
  return NameOf(kNames, static_cast<int>(lifecycle));
}

const char* ScopeName(ScopeCode scope) {
  static const char* const kNames[] = {"device", "user", "application", "user+application"};
  return NameOf(kNames, static_cast<int>(scope));
}

const char* ResultKindName(ResultKindCode kind) {
  static const char* const kNames[] = {"phantom", "tracker", "pivot",  "touch",
                                       "view",    "world",   "screen", "projector"};
  return NameOf(kNames, static_cast<int>(kind));
}

const char* EyeName(EyeCode eye) {
  static const char* const kNames[] = {"left", "right"};
  return NameOf(kNames, static_cast<int>(eye));
}

}  // namespace colocate::client
