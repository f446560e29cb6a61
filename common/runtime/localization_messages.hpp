#pragma once
/// The one place where wire messages (transport/messages.hpp, row-major arrays) become the localization
/// code's typed inputs (Eigen, frame-named) and its outputs become messages again. Only service nodes and
/// tools call these; cores never see a msg:: struct of these topics. Received samples were validated by
/// the transport first (finite values, unit quaternions, symmetric PSD covariances).

#include <cstdint>

#include "localization/camera_intake.hpp"
#include "localization/odometry.hpp"
#include "localization/target_homography.hpp"
#include "localization/target_view.hpp"
#include "localization/uav_error.hpp"
#include "localization/uav_homography.hpp"
#include "localization/vehicle_estimate.hpp"
#include "mapping/target_map.hpp"
#include "transport/messages.hpp"

namespace daisy::runtime {

/// The status on the wire and in the map (kRetired has no map counterpart: kUnknown).
msg::TargetStatus toMessage(mapping::TargetStatus status);
mapping::TargetStatus toTargetStatus(msg::TargetStatus status);

localization::CameraCalibration toCalibration(const msg::CameraInfo& info);
msg::CameraInfo toMessage(const localization::CameraCalibration& calibration, std::int64_t stamp_ns);

localization::TargetView toTargetView(const msg::TargetObservation& observation);
msg::TargetObservation toMessage(const localization::TargetView& view);
localization::FrameObservations toFrameObservations(const msg::FrameFeatures& features);
msg::FrameFeatures toMessage(const localization::FrameObservations& observations);

localization::StampedHomography toStampedHomography(const msg::HomographyEstimate& estimate);
msg::HomographyEstimate toMessage(const localization::StampedHomography& homography);

/// Another source's map record: its target id and estimate.
mapping::ExternalEstimate toExternalEstimate(const msg::TargetEstimate& estimate);

localization::OdometrySample toOdometrySample(const msg::Odometry& odometry);
/// This source's estimate of a map entry; `fallback_stamp_ns` stamps one that has none of its own (a
/// surveyed target).
msg::TargetEstimate toMessage(const mapping::MapEntry& entry, std::uint64_t source_id,
                              std::int64_t fallback_stamp_ns);

localization::UavTrack toUavTrack(msg::UavStatus status);
msg::UavStatus toMessage(localization::UavTrack track);
/// daisy/uav/homography, field for field; a view the wire leaves empty (target id 0) is unseen.
localization::UavHomographySample toUavHomographySample(const msg::UavHomography& sample);
msg::UavHomography toMessage(const localization::UavHomographySample& sample);
msg::UavError toMessage(const localization::UavErrorEstimate& error, std::uint64_t source_id);

msg::VehiclePose toMessage(const localization::VehicleEstimate& estimate, std::uint64_t vehicle_id,
                           std::uint64_t source_id, std::int64_t stamp_ns);

}  // namespace daisy::runtime
