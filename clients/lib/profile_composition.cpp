#include "clients/lib/profile_composition.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>

namespace colocate::client {
namespace {

bool IsHotspot(ResultKindCode kind) { return kind == RESULT_PIVOT || kind == RESULT_TOUCH; }

// A slot of a profile: (kind, eye), and for pivot and touch (kind, tool), as storage composes
// (storage::ComposeProfile: one hotspot per tool).
struct Slot {
  ResultKindCode kind = RESULT_VIEW;
  std::optional<EyeCode> eye;
  std::string tool;
  bool operator==(const Slot& o) const { return kind == o.kind && eye == o.eye && tool == o.tool; }
};

// The hotspot a pivot or touch reference of `profile` names (by result id), or nullptr.
const Hotspot* HotspotOf(const Profile& profile, const ResultRef& ref) {
  for (const Hotspot& h : profile.hotspots) {
    if (h.method == ref.kind && h.result_id == ref.result_id) return &h;
  }
  return nullptr;
}

// A hotspot reference without its hotspot (no server publishes one) has tool "".
Slot SlotOf(const Profile& profile, const ResultRef& ref) {
  Slot slot{ref.kind, ref.eye, {}};
  if (IsHotspot(ref.kind)) {
    if (const Hotspot* h = HotspotOf(profile, ref)) slot.tool = h->tool;
  }
  return slot;
}

// The index in profile.results of the reference filling `slot`, or -1.
int FindSlot(const Profile& profile, const Slot& slot) {
  for (std::size_t i = 0; i < profile.results.size(); ++i) {
    if (SlotOf(profile, profile.results[i]) == slot) return static_cast<int>(i);
  }
  return -1;
}

// Moves the payload of `ref` (its eye, head frame, hotspot or world frame) from `from` to `to`,
// replacing what `to` held for that slot (for a hotspot: that tool's of that method only).
void TakeSlot(Profile& to, const Profile& from, const ResultRef& ref) {
  const Slot slot = SlotOf(from, ref);
  const int have = FindSlot(to, slot);  // before the hotspots change
  switch (ref.kind) {
    case RESULT_VIEW:
      if (!ref.eye) {
        to.X_receiver_head = from.X_receiver_head;
        to.eye_separation_mm = from.eye_separation_mm;
      } else if (*ref.eye == EYE_LEFT) {
        to.left_eye = from.left_eye;
      } else {
        to.right_eye = from.right_eye;
      }
      break;
    case RESULT_PIVOT:
    case RESULT_TOUCH: {
      to.hotspots.erase(std::remove_if(to.hotspots.begin(), to.hotspots.end(),
                                       [&](const Hotspot& h) {
                                         return h.method == slot.kind && h.tool == slot.tool;
                                       }),
                        to.hotspots.end());
      if (const Hotspot* h = HotspotOf(from, ref)) to.hotspots.push_back(*h);
      break;
    }
    case RESULT_WORLD:
      to.world_frame = from.world_frame;
      break;
    default:
      break;  // device kinds: listed in `results` only, and the same in both keys
  }
  if (have >= 0) {
    to.results[static_cast<std::size_t>(have)] = ref;
  } else {
    to.results.push_back(ref);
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
    // Slot by slot, a hotspot's slot being its tool's: an application's pivot for one tool
    // outranks that tool's device default only, and the user's own for that tool outranks it.
    const int mine = FindSlot(own, SlotOf(*defaults, ref));
    if (mine >= 0 && own.results[static_cast<std::size_t>(mine)].source != SCOPE_DEVICE) {
      continue;  // the user's own wins
    }
    if (ref.kind == RESULT_VIEW) {
      // A view result belongs to a user (the server refuses an application's), so the
      // prediction, made of the view and device results, is the user's: none is taken over.
      throw std::invalid_argument("ComposeProfile: application '" + application +
                                  "''s defaults hold a view result (" +
                                  std::to_string(ref.result_id) + "); eyes belong to a user");
    }
    TakeSlot(out, *defaults, ref);
  }
  // The server's order: results by kind, eye, then a hotspot's tool; hotspots in result order
  // (pivot, then touch; each by tool), so that FindHotspot picks the same tip as from a pair's
  // own key.
  auto rank = [&](const ResultRef& r) {
    const Slot slot = SlotOf(out, r);
    return std::make_tuple(static_cast<int>(slot.kind), slot.eye ? static_cast<int>(*slot.eye) : -1,
                           slot.tool);
  };
  std::sort(out.results.begin(), out.results.end(),
            [&](const ResultRef& a, const ResultRef& b) { return rank(a) < rank(b); });
  std::stable_sort(out.hotspots.begin(), out.hotspots.end(),
                   [](const Hotspot& a, const Hotspot& b) {
                     return std::tie(a.method, a.tool) < std::tie(b.method, b.tool);
                   });
  out.defaults_revision = defaults->revision;
  out.revision = std::max(own.revision, defaults->revision);
  out.updated_us = std::max(own.updated_us, defaults->updated_us);
  return out;
}

}  // namespace colocate::client
