#pragma once
/// The one convention every core follows for what it did with an input: an enum per decision (why a
/// camera calibration, a frame or a map record was taken or not), with `toString(E)` giving the reason's
/// counter suffix and `dispositionOf(E)` saying whether it was accepted, ignored (not for this service:
/// another vehicle's frame) or dropped (bad or late input, counted and logged). Heartbeat counter names come
/// from the enums: a decision's as "<disposition>.<reason>" (counterName); an event of the work itself
/// (an estimate made, a step that failed) as its category ("processed.", "estimates.", "seed.", "chain.")
/// and its enum's toString. No code compares reason strings, so a renamed reason cannot count elsewhere.

#include <string>

namespace daisy::runtime {

enum class Disposition { kAccepted, kIgnored, kDropped };

inline const char* toString(Disposition disposition) {
  switch (disposition) {
    case Disposition::kAccepted:
      return "accepted";
    case Disposition::kIgnored:
      return "ignored";
    case Disposition::kDropped:
      return "dropped";
  }
  return "dropped";
}

/// Whether a decision took the input.
template <class E>
bool isAccepted(E decision) {
  return dispositionOf(decision) == Disposition::kAccepted;
}

/// Whether a decision dropped the input (bad or late: counted and logged).
template <class E>
bool isDropped(E decision) {
  return dispositionOf(decision) == Disposition::kDropped;
}

/// "<disposition>.<reason>" of a decision enum `E` (found by argument-dependent lookup: `toString(E)`,
/// `dispositionOf(E)` in E's namespace), e.g. "dropped.stale", "ignored.other_vehicle".
template <class E>
std::string counterName(E decision) {
  return std::string(toString(dispositionOf(decision))) + "." + toString(decision);
}

/// The same for an accepted input, qualified by what was accepted: "accepted.<what>" (e.g. the topic).
template <class E>
std::string counterName(E decision, const std::string& accepted_what) {
  if (dispositionOf(decision) == Disposition::kAccepted) return "accepted." + accepted_what;
  return counterName(decision);
}

/// A counter to add 1 to, and whether it counts a drop (which a node also logs, at a limited rate).
struct CountedEvent {
  std::string counter;
  bool dropped = false;
};

/// The counted event of a decision.
template <class E>
CountedEvent countedEvent(E decision) {
  return {counterName(decision), isDropped(decision)};
}

}  // namespace daisy::runtime
