#include "clients/lib/profile_composition.hpp"

#include <algorithm>
#include <stdexcept>

namespace colocate::client {
namespace {

bool SameSlot(const ResultRef& a, const ResultRef& b) { return a.kind == b.kind && a.eye == b.eye; }

const ResultRef* SlotOf(const Profile& profile, const ResultRef& slot) {
  for (const ResultRef& ref : profile.results) {
    if (SameSlot(ref, slot)) return &ref;
  }
  return nullptr;
}

// Moves the payload of `slot` (its eye, head frame, hotspot or world frame) from `from` to `to`,
// replacing what `to` held for that slot.
void TakeSlot(Profile& to, const Profile& from, const ResultRef& slot) {
  switch (slot.kind) {
    case RESULT_VIEW:
      if (!slot.eye) {
        to.X_receiver_head = from.X_receiver_head;
        to.eye_separation_mm = from.eye_separation_mm;
      } else if (*slot.eye == EYE_LEFT) {
        to.left_eye = from.left_eye;
      } else {
        to.right_eye = from.right_eye;
      }
      break;
    case RESULT_PIVOT:
    case RESULT_TOUCH: {
      to.hotspots.erase(std::remove_if(to.hotspots.begin(), to.hotspots.end(),
                                       [&](const Hotspot& h) { return h.method == slot.kind; }),
                        to.hotspots.end());
      for (const Hotspot& h : from.hotspots) {
        if (h.method == slot.kind) to.hotspots.push_back(h);
      }
      break;
    }
    case RESULT_WORLD:
      to.world_frame = from.world_frame;
      break;
    default:
      break;  // device kinds: listed in `results` only, and the same in both keys
  }
  const auto it = std::find_if(to.results.begin(), to.results.end(),
                               [&](const ResultRef& r) { return SameSlot(r, slot); });
  if (it != to.results.end()) {
    *it = slot;
  } else {
    to.results.push_back(slot);
  }
}

}  // namespace

Profile ComposeProfile(const Profile& own, const Profile* defaults,
                       const std::string& application) {
  if (own.user.empty() || !own.application.empty()) {
    throw std::invalid_argument(
        "ComposeProfile: own must be a user's application-independent "
        "profile, got user '" +
        own.user + "' application '" + own.application + "'");
  }
  Profile out = own;
  out.application = application;
  if (defaults == nullptr) return out;
  if (!defaults->user.empty() || defaults->application != application) {
    throw std::invalid_argument("ComposeProfile: defaults must be application '" + application +
                                "''s defaults, got user '" + defaults->user + "' application '" +
                                defaults->application + "'");
  }
  int view_from_defaults = 0, view_from_own = 0;
  for (const ResultRef& ref : defaults->results) {
    if (ref.source != SCOPE_APPLICATION) continue;  // device results: the same in both keys
    const ResultRef* mine = SlotOf(own, ref);
    if (mine != nullptr && mine->source != SCOPE_DEVICE) continue;  // the user's own wins
    TakeSlot(out, *defaults, ref);
    if (ref.kind == RESULT_VIEW) ++view_from_defaults;
  }
  for (const ResultRef& ref : out.results) {
    if (ref.kind == RESULT_VIEW && ref.source == SCOPE_USER) ++view_from_own;
  }
  if (view_from_defaults > 0) {
    if (view_from_own == 0) {
      out.predicted_colocation = defaults->predicted_colocation;
      out.predicted_colocation_missing = defaults->predicted_colocation_missing;
    } else {
      out.predicted_colocation.reset();
      out.predicted_colocation_missing = "the eyes and head frame come partly from user '" +
                                         own.user + "''s profile and partly from application '" +
                                         application + "''s defaults: no prediction for the mix";
    }
  }
  std::sort(out.results.begin(), out.results.end(), [](const ResultRef& a, const ResultRef& b) {
    const int ea = a.eye ? static_cast<int>(*a.eye) : -1,
              eb = b.eye ? static_cast<int>(*b.eye) : -1;
    return a.kind != b.kind ? a.kind < b.kind : ea < eb;
  });
  out.revision = std::max(own.revision, defaults->revision);
  out.updated_us = std::max(own.updated_us, defaults->updated_us);
  return out;
}

}  // namespace colocate::client
