// ComposeProfile: the profile fallback chain (ProfileQuery) over a list of active results, slot
// by slot; one hotspot per tool (HotspotTool).
#include <map>
#include <stdexcept>
#include <tuple>

#include "storage/names.hpp"
#include "storage/results.hpp"

namespace colocate::storage {
namespace {

// Precedence of a scope in the profile fallback chain (lower wins).
int Precedence(Scope scope) {
  switch (scope) {
    case Scope::kUserApplication:
      return 0;
    case Scope::kUser:
      return 1;
    case Scope::kApplication:
      return 2;
    case Scope::kDevice:
      return 3;
  }
  return 4;
}

bool IsHotspot(ResultKind kind) { return kind == ResultKind::kPivot || kind == ResultKind::kTouch; }

}  // namespace

std::string HotspotTool(const ResultRecord& r) {
  if (r.slot.scope == Scope::kDevice) return r.slot.device;
  return r.tool.empty() ? "stylus" : r.tool;
}

Profile ComposeProfile(std::string user, std::optional<std::string> application,
                       const std::vector<const ResultRecord*>& candidates) {
  // Candidates per slot: (kind, eye, tool); eye -1 none, 0 left, 1 right, tool "" but for pivot
  // and touch (one hotspot per tool), so the map orders entries by kind, eye, tool.
  using SlotKey = std::tuple<int, int, std::string>;
  std::map<SlotKey, std::vector<const ResultRecord*>> by_slot;
  for (const ResultRecord* r : candidates) {
    by_slot[{static_cast<int>(r->slot.kind), r->slot.eye ? static_cast<int>(*r->slot.eye) : -1,
             IsHotspot(r->slot.kind) ? HotspotTool(*r) : std::string()}]
        .push_back(r);
  }
  Profile profile{std::move(user), std::move(application), {}};
  for (const auto& [key, slot_candidates] : by_slot) {
    // The precedence first: only two candidates at the slot's highest level present conflict.
    const ResultRecord* best = nullptr;
    for (const ResultRecord* r : slot_candidates) {
      if (best == nullptr || Precedence(r->slot.scope) < Precedence(best->slot.scope)) best = r;
    }
    for (const ResultRecord* r : slot_candidates) {
      if (r == best || Precedence(r->slot.scope) != Precedence(best->slot.scope)) continue;
      const std::string slot =
          std::string(ToString(r->slot.kind)) +
          (IsHotspot(r->slot.kind) ? " of tool '" + HotspotTool(*r) + "'" : "");
      if (r->slot.scope == Scope::kDevice) {
        throw std::invalid_argument("profile: two device defaults for " + slot + " (" +
                                    best->slot.workbench + "/" + best->slot.device + " and " +
                                    r->slot.workbench + "/" + r->slot.device +
                                    "); name the workbench");
      }
      throw std::invalid_argument("profile: two " + std::string(ToString(r->slot.scope)) +
                                  " results for " + slot + " (" + std::to_string(best->id) +
                                  " and " + std::to_string(r->id) + ")");
    }
    profile.entries.push_back(ProfileEntry{*best, best->slot.scope});
  }
  return profile;
}

const ProfileEntry* Profile::Find(ResultKind kind, std::optional<Eye> eye) const {
  for (const auto& entry : entries) {
    if (entry.result.slot.kind == kind && entry.result.slot.eye == eye) return &entry;
  }
  return nullptr;
}

const ProfileEntry* Profile::FindHotspot(ResultKind kind, const std::string& tool) const {
  if (!IsHotspot(kind)) return nullptr;
  for (const auto& entry : entries) {
    if (entry.result.slot.kind == kind && HotspotTool(entry.result) == tool) return &entry;
  }
  return nullptr;
}

}  // namespace colocate::storage
