#include "message_json.hpp"

#include <gtest/gtest.h>

namespace daisy::tools {
namespace {

TEST(MessageJson, ImageGivesMetadataAndByteCountNotPixels) {
  msg::Image image;
  image.camera_id = 18446744073709551615ull;
  image.stamp_ns = 123;
  image.width_px = 4;
  image.height_px = 2;
  image.step_bytes = 4;
  image.encoding = "mono8";
  image.pixels.assign(8, 7);
  const nlohmann::json j = toJson(image);
  EXPECT_EQ(j.at("pixel_bytes"), 8);
  EXPECT_FALSE(j.contains("pixels"));
  EXPECT_EQ(j.at("camera_id").get<std::uint64_t>(), 18446744073709551615ull) << "ids stay exact";
  EXPECT_EQ(j.at("encoding"), "mono8");
}

TEST(MessageJson, EnumsAreNamed) {
  msg::Heartbeat beat;
  beat.state = msg::ServiceState::kDegraded;
  beat.counters = {{"dropped.nan", 2}};
  const nlohmann::json j = toJson(beat);
  EXPECT_EQ(j.at("state"), "degraded");
  EXPECT_EQ(j.at("counters").at("dropped.nan"), 2);
  msg::TargetEstimate target;
  target.status = msg::TargetStatus::kCalibrated;
  EXPECT_EQ(toJson(target).at("status"), "calibrated");
  msg::SimTruth truth;
  truth.kind = msg::EntityKind::kCamera;
  EXPECT_EQ(toJson(truth).at("kind"), "camera");
}

TEST(MessageJson, NestedFieldsKeepTheirIdlNames) {
  msg::VehiclePose pose;
  pose.T_G_V.position_m = {1, 2, 3};
  pose.sources.push_back({5, 6, 4});
  const nlohmann::json j = toJson(pose);
  EXPECT_EQ(j.at("T_G_V").at("position_m"), nlohmann::json::array({1.0, 2.0, 3.0}));
  EXPECT_EQ(j.at("sources")[0].at("paper_case"), 4);
  EXPECT_EQ(j.at("covariance").size(), 36u);
  msg::HomographyEstimate h;
  h.candidates.resize(2);
  h.chosen_index = 1;
  const nlohmann::json hj = toJson(h);
  EXPECT_EQ(hj.at("candidates").size(), 2u);
  EXPECT_EQ(hj.at("chosen_index"), 1);
  EXPECT_EQ(hj.at("G_plane").size(), 9u);
}

}  // namespace
}  // namespace daisy::tools
