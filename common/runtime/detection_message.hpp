#pragma once
/// A detector's target (common/vision) as the localization code takes it and as daisy/features carries it:
/// undistorted corners and their covariances, the id by the site's one rule (localization::targetId).
/// Used by the feature service and by the mothership's goal, which detects its a-priori image once.

#include <optional>

#include "localization/target_view.hpp"
#include "transport/messages.hpp"
#include "vision/detector.hpp"

namespace daisy::runtime {

/// nullopt for a detection without an id.
std::optional<localization::TargetView> targetViewOf(const vision::TargetDetection& detection);
/// targetViewOf on the wire.
std::optional<msg::TargetObservation> observationOf(const vision::TargetDetection& detection);

}  // namespace daisy::runtime
