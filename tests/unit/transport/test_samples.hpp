#pragma once
// Deterministic, valid sample messages for the transport tests: every field set, distinct per
// key and revision, so that a field-by-field comparison catches any conversion slip.

#include <cmath>
#include <cstdint>
#include <string>

#include "transport/message_traits.hpp"
#include "transport/messages.hpp"

namespace daisy::transport::testing {

inline constexpr std::int64_t kStampBase = 1'700'000'000'000'000'000;

/// stamp_ns encodes key and revision: kStampBase + revision * 1000 + key.
inline std::int64_t stampFor(std::uint64_t key, std::uint64_t revision) {
  return kStampBase + static_cast<std::int64_t>(revision * 1000 + key);
}
inline std::uint64_t revisionOfStamp(std::int64_t stamp_ns) {
  return static_cast<std::uint64_t>(stamp_ns - kStampBase) / 1000;
}

inline double value(std::uint64_t key, std::uint64_t revision, int field) {
  // Irrational-looking doubles: a lossy conversion (float, text) would change them.
  return std::sqrt(2.0 + static_cast<double>(key)) * 0.1 * (field + 1) + static_cast<double>(revision) / 3.0;
}

inline msg::Pose makePose(std::uint64_t key, std::uint64_t revision) {
  msg::Pose pose;
  pose.position_m = {value(key, revision, 1), -value(key, revision, 2), value(key, revision, 3)};
  const double half = 0.5 * (0.3 + 0.1 * static_cast<double>(key) + 0.01 * static_cast<double>(revision));
  const double s = std::sin(half) / std::sqrt(3.0);
  pose.quaternion_wxyz = {std::cos(half), s, -s, s};
  return pose;
}

/// Symmetric and strictly diagonally dominant, hence positive definite.
inline std::array<double, 36> makeCovariance(std::uint64_t key, std::uint64_t revision) {
  std::array<double, 36> c{};
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      c[i * 6 + j] = i == j ? 1.0 + value(key, revision, i) : 1e-3 * value(key, revision, i + j);
    }
  }
  return c;
}

template <class T>
T makeSample(std::uint64_t key, std::uint64_t revision);

template <>
inline msg::Image makeSample<msg::Image>(std::uint64_t key, std::uint64_t revision) {
  msg::Image m;
  m.camera_id = 100 + key;
  m.vehicle_id = 200 + key;
  m.stamp_ns = stampFor(key, revision);
  m.sequence_number = revision;
  m.width_px = 7;
  m.height_px = 5;
  m.encoding = "rgb8";
  m.step_bytes = 7 * 3 + 3;  // padded rows
  m.pixels.resize(m.step_bytes * m.height_px);
  for (std::size_t i = 0; i < m.pixels.size(); ++i) {
    m.pixels[i] = static_cast<std::uint8_t>(i * 7 + key * 13 + revision);
  }
  return m;
}

template <>
inline msg::CameraInfo makeSample<msg::CameraInfo>(std::uint64_t key, std::uint64_t revision) {
  msg::CameraInfo m;
  m.camera_id = key;
  m.vehicle_id = 77 + key;
  m.camera_name = "cam-" + std::to_string(key) + "-fwd";
  m.stamp_ns = stampFor(key, revision);
  m.width_px = 640;
  m.height_px = 480;
  m.fx_px = 600.0 + value(key, revision, 0);
  m.fy_px = 601.0 + value(key, revision, 1);
  m.cx_px = 320.0 + value(key, revision, 2);
  m.cy_px = 240.0 + value(key, revision, 3);
  m.skew_px = value(key, revision, 4) * 1e-3;
  m.distortion = {-0.1 * value(key, revision, 5), 0.01, 1e-4, -2e-4, value(key, revision, 6) * 1e-3};
  m.T_V_C = makePose(key, revision);
  return m;
}

template <>
inline msg::FrameFeatures makeSample<msg::FrameFeatures>(std::uint64_t key, std::uint64_t revision) {
  msg::FrameFeatures m;
  m.camera_id = key;
  m.vehicle_id = 3 + key;
  m.stamp_ns = stampFor(key, revision);
  m.sequence_number = 10 * revision + key;
  for (std::uint64_t t = 0; t < 3; ++t) {
    msg::TargetObservation o;
    o.target_id = 1000 + t;
    o.family = t == 2 ? "colour" : "apriltag36h11";
    o.code = static_cast<std::uint32_t>(t + key);
    for (int i = 0; i < 8; ++i) o.corners_px[i] = 100.0 * value(key, revision, i + static_cast<int>(t));
    for (int i = 0; i < 16; ++i) o.corner_covariance_px2[i] = (i % 5 == 0) ? 0.25 : 0.01 * value(key, t, i);
    m.targets.push_back(o);
  }
  return m;
}

template <>
inline msg::HomographyEstimate makeSample<msg::HomographyEstimate>(std::uint64_t key, std::uint64_t revision) {
  msg::HomographyEstimate m;
  m.camera_id = key;
  m.vehicle_id = 5 + key;
  m.target_id = 900 + key;
  m.reference_camera_id = 50 + key;
  m.stamp_ns = stampFor(key, revision);
  m.sequence_number = revision;
  for (int i = 0; i < 9; ++i) {
    m.G[i] = value(key, revision, i);
    m.H[i] = -value(key, revision, i + 9);
    m.G_plane[i] = value(key, revision, i + 30);
  }
  m.alpha = value(key, revision, 20);
  m.reference_distance_m = value(key, revision, 21);
  for (int c = 0; c < 4; ++c) {
    msg::DecompositionCandidate d;
    for (int i = 0; i < 9; ++i) d.R[i] = value(key, c, i);
    for (int i = 0; i < 3; ++i) {
      d.x_h[i] = value(key, c, 10 + i);
      d.n[i] = -value(key, c, 20 + i);
    }
    d.reprojection_error_px = 0.5 * c;
    d.visible = (c % 2) == 0;
    m.candidates.push_back(d);
  }
  m.chosen_index = 2;
  m.margin = value(key, revision, 40);
  m.choice_reason = "visible, smallest reprojection error; normal closest to prior";
  return m;
}

template <>
inline msg::VehiclePose makeSample<msg::VehiclePose>(std::uint64_t key, std::uint64_t revision) {
  msg::VehiclePose m;
  m.vehicle_id = key;
  m.source_id = 0xB000000000000000ULL + key;
  m.stamp_ns = stampFor(key, revision);
  m.T_G_V = makePose(key, revision);
  m.covariance = makeCovariance(key, revision);
  m.sources = {{11, 21, 1}, {12, 22, 4}};
  m.status = static_cast<msg::PoseStatus>(key % 2);
  m.coasted_s = 0.25 * static_cast<double>(revision);
  return m;
}

template <>
inline msg::Odometry makeSample<msg::Odometry>(std::uint64_t key, std::uint64_t revision) {
  msg::Odometry m;
  m.vehicle_id = key;
  m.source_id = 0xC000000000000000ULL + key;
  m.stamp_ns = stampFor(key, revision);
  m.T_O_V = makePose(key, revision);
  m.linear_mps = {value(key, revision, 4), -value(key, revision, 5), 0.0};
  m.angular_radps = {0.0, 0.0, value(key, revision, 6)};
  m.covariance = makeCovariance(key, revision);
  return m;
}

template <>
inline msg::TargetEstimate makeSample<msg::TargetEstimate>(std::uint64_t key, std::uint64_t revision) {
  msg::TargetEstimate m;
  m.target_id = key;
  m.source_id = 0xA000000000000000ULL + key * 3;  // high bits set: catches byte-order slips
  m.target_name = "t" + std::to_string(key);
  m.family = "apriltag36h11";
  m.code = static_cast<std::uint32_t>(key + 1);
  m.size_m = 0.3;
  m.stamp_ns = stampFor(key, revision);
  m.T_G_T = makePose(key + 1, revision);
  m.covariance = makeCovariance(key + 2, revision);
  m.status = static_cast<msg::TargetStatus>((key + revision) % 5);
  m.observation_count = static_cast<std::uint32_t>(10 * revision + 1);
  m.revision = revision;
  return m;
}

template <>
inline msg::UavHomography makeSample<msg::UavHomography>(std::uint64_t key, std::uint64_t revision) {
  msg::UavHomography m;
  m.uav_id = key;
  m.camera_id = 0xC0000000000000E0ULL + key;
  m.vehicle_id = 77 + key;
  m.stamp_ns = stampFor(key, revision);
  m.sequence_number = revision;
  m.status = static_cast<msg::UavStatus>((key + 1) % 3);
  m.detail = "detail " + std::to_string(key);
  msg::TargetObservation* observations[] = {&m.drone, &m.reference, &m.desired, &m.reference_apriori};
  for (int o = 0; o < 4; ++o) {
    auto& t = *observations[o];
    t.target_id = 900 + key + static_cast<std::uint64_t>(o);
    t.family = "apriltag36h11";
    t.code = static_cast<std::uint32_t>(20 + o);
    for (int i = 0; i < 8; ++i) t.corners_px[i] = 100.0 * value(key, revision, i + 8 * o);
    for (int i = 0; i < 16; ++i) t.corner_covariance_px2[i] = (i % 5 == 0) ? 0.25 : 0.0;
  }
  for (int i = 0; i < 9; ++i) m.R_star_r[i] = value(key, revision, 60 + i);
  m.reference_depth_m = 6.0 + value(key, revision, 70);
  msg::UavPlaneHomography* planes[] = {&m.G, &m.G_rd, &m.G_r};
  for (int p = 0; p < 3; ++p) {
    auto& h = *planes[p];
    for (int i = 0; i < 9; ++i) {
      h.G[i] = value(key, revision, 80 + 10 * p + i);
      h.H[i] = -value(key, revision, 110 + 10 * p + i);
    }
    for (int i = 0; i < 4; ++i) h.alpha[i] = 1.0 + value(key, revision, 140 + 4 * p + i);
    for (int c = 0; c < 2 + p; ++c) {
      msg::DecompositionCandidate d;
      for (int i = 0; i < 9; ++i) d.R[i] = value(key, c + p, i);
      for (int i = 0; i < 3; ++i) {
        d.x_h[i] = value(key, c, 10 + i + p);
        d.n[i] = -value(key, c, 20 + i + p);
      }
      d.reprojection_error_px = 0.25 * c;
      d.visible = (c % 2) == 0;
      h.candidates.push_back(d);
    }
    h.known_normal = h.candidates.back();
    h.known_normal.reprojection_error_px = 0.125 * p;
    h.chosen_index = p;
    h.margin = value(key, revision, 160 + p);
  }
  return m;
}

template <>
inline msg::UavError makeSample<msg::UavError>(std::uint64_t key, std::uint64_t revision) {
  msg::UavError m;
  m.uav_id = key;
  m.source_id = 0xC0000000000000F0ULL + key;
  m.stamp_ns = stampFor(key, revision);
  for (int i = 0; i < 3; ++i) {
    m.e_v[i] = value(key, revision, i);
    m.e_omega[i] = -value(key, revision, 3 + i);
  }
  m.status = static_cast<msg::UavStatus>(key % 3);
  for (int i = 0; i < 9; ++i) {
    m.R_prime[i] = value(key, revision, 10 + i);
    m.R_rd[i] = value(key, revision, 40 + i);
  }
  for (int i = 0; i < 6; ++i) m.covariance[i * 7] = 1e-6 * (1 + i);  // diagonal: PSD
  for (int i = 0; i < 3; ++i) m.m_e[i] = value(key, revision, 50 + i);
  m.reference_depth_m = 6.0 + value(key, revision, 55);
  m.depth_ratios = {value(key, revision, 30), value(key, revision, 31)};
  m.detail = "detail " + std::to_string(key);
  return m;
}

template <>
inline msg::VelocityCommand makeSample<msg::VelocityCommand>(std::uint64_t key, std::uint64_t revision) {
  msg::VelocityCommand m;
  m.uav_id = key;
  m.source_id = 0xC0000000000000F1ULL + key;
  m.stamp_ns = stampFor(key, revision);
  m.mode = key % 2 ? msg::CommandMode::kSteer : msg::CommandMode::kHold;
  for (int i = 0; i < 3; ++i) {
    m.linear_mps[i] = value(key, revision, i);
    m.angular_radps[i] = -value(key, revision, 3 + i);
  }
  m.saturated = revision % 2 == 1;
  m.reason = "reason " + std::to_string(revision);
  return m;
}

template <>
inline msg::SimTruth makeSample<msg::SimTruth>(std::uint64_t key, std::uint64_t revision) {
  msg::SimTruth m;
  m.entity_id = key;
  m.source_id = 0xD000000000000000ULL + 5 * key;
  m.kind = static_cast<msg::EntityKind>(key % 4);
  m.name = "entity-" + std::to_string(key);
  m.stamp_ns = stampFor(key, revision);
  m.T_G_E = makePose(key, revision);
  m.linear_velocity_mps = {value(key, revision, 0), 0.0, -value(key, revision, 1)};
  m.angular_velocity_radps = {0.0, value(key, revision, 2), 0.0};
  return m;
}

template <>
inline msg::Heartbeat makeSample<msg::Heartbeat>(std::uint64_t key, std::uint64_t revision) {
  msg::Heartbeat m;
  m.service_id = key;
  m.instance_id = 0xE000000000000000ULL + 7 * key;
  m.service_name = "service-" + std::to_string(key);
  m.host = "host-a";
  m.pid = static_cast<std::uint32_t>(4000 + key);
  m.stamp_ns = stampFor(key, revision);
  m.sequence_number = revision;
  m.state = static_cast<msg::ServiceState>(revision % 4);
  m.detail = revision % 2 ? "" : "all good";
  for (std::uint64_t i = 0; i < revision % 3; ++i) m.counters.push_back({"dropped.reason-" + std::to_string(i), key + i});
  return m;
}

/// The key of a sample's instance, and for unkeyed images the camera id offset back.
template <class T>
std::uint64_t keyOf(const T& m) {
  return MessageTraits<T>::key(m)[0];
}
template <>
inline std::uint64_t keyOf<msg::Image>(const msg::Image& m) {
  return m.camera_id - 100;
}
template <>
inline std::uint64_t keyOf<msg::TargetEstimate>(const msg::TargetEstimate& m) {
  return m.target_id;
}

}  // namespace daisy::transport::testing
