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
  for (const ResultRef& ref : defaults->results) {
    if (ref.source != SCOPE_APPLICATION) continue;  // device results: the same in both keys
    const ResultRef* mine = SlotOf(own, ref);
    if (mine != nullptr && mine->source != SCOPE_DEVICE) continue;  // the user's own wins
    if (ref.kind == RESULT_VIEW) {
      // A view result belongs to a user (the server refuses an application's), so the
      // prediction, made of the view and device results, is the user's: none is taken over.
      throw std::invalid_argument("ComposeProfile: application '" + application +
                                  "''s defaults hold a view result (" +
                                  std::to_string(ref.result_id) + "); eyes belong to a user");
    }
    TakeSlot(out, *defaults, ref);
  }
  // The server's order: results by kind then eye, hotspots in result order (pivot, then
  // touch), so that FindHotspot picks the same tip as from a pair's own key.
  auto eye_rank = [](const ResultRef& r) { return r.eye ? static_cast<int>(*r.eye) : -1; };
  std::sort(out.results.begin(), out.results.end(), [&](const ResultRef& a, const ResultRef& b) {
    return a.kind != b.kind ? a.kind < b.kind : eye_rank(a) < eye_rank(b);
  });
  std::stable_sort(out.hotspots.begin(), out.hotspots.end(),
                   [](const Hotspot& a, const Hotspot& b) { return a.method < b.method; });
  out.defaults_revision = defaults->revision;
  out.revision = std::max(own.revision, defaults->revision);
  out.updated_us = std::max(own.updated_us, defaults->updated_us);
  return out;
}

}  // namespace colocate::client
