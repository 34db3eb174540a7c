#pragma once

#include <string>

#include "clients/lib/profile.hpp"

namespace colocate::client {

// The profile of a (user, application) pair that has no key of its own, composed from the
// user's application-independent profile (key (user, "")) and the application's defaults (key
// ("", application)), as the server would have composed it (storage::ProfileQuery): for every
// slot, (kind, eye) and for a hotspot (kind, tool), the user's own result wins, then the
// application's default, then the workbench's device result. A hotspot's slot is its tool's
// (Hotspot::tool, found by the reference's result id): an application's pivot for one tool
// replaces that tool's device pivot only, and a workbench with two trackers keeps two. The server
// publishes a pair's own key only where a user+application result exists, so that its keys grow
// with users + applications, not with their product (server/core/state_publisher.hpp).
//
// `defaults` may be null (an application with no results of its own: the user's profile under
// the application's name). The predicted colocation is the user's (view results belong to a
// user; defaults holding one are refused). Hotspots (by method, then tool) and results (by kind,
// eye, then tool) are in the server's order, so FindHotspot picks the tip a pair's own key
// would. Revision and update time are the larger of
// the two keys', defaults_revision the defaults' (an update of either changes the pair).
// Throws std::invalid_argument when `own` is not an application-independent profile or
// `defaults` not the application's defaults.
Profile ComposeProfile(const Profile& own, const Profile* defaults, const std::string& application);

}  // namespace colocate::client
