#pragma once

#include "idl/colocate.h"

// Names of the IDL's enumerations as people read them ("ok", "invalid-argument", "active").
// Out-of-range values (a malformed message) give "unknown".
namespace colocate::client {

const char* StatusName(StatusCode status);
const char* LifecycleName(LifecycleCode lifecycle);
const char* ScopeName(ScopeCode scope);
const char* ResultKindName(ResultKindCode kind);  // as `colocate solve --kind` spells them
const char* EyeName(EyeCode eye);

}  // namespace colocate::client
