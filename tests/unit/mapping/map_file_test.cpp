#include "mapping/map_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

namespace daisy::mapping {
namespace {

namespace fs = std::filesystem;

class MapFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("daisy_map_file_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TargetMap exampleMap() {
  TargetMap map;
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() << 0, 0, 2.5;
  map.addSurveyed({(1ULL << 32) | 0, "ref0", "apriltag36h11", 0, 0.3, 0.3}, T);
  map.addTarget({(1ULL << 32) | 1, "t1", "apriltag36h11", 1, 0.3, 0.3});
  map.addTarget({(2ULL << 32) | 0, "red0", "colour", 0, 0.3, 0.15});
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 0.003);
  for (int k = 0; k < 7; ++k) {
    TargetObservation o;
    o.T_G_T = T;
    o.T_G_T.translation() << 1.2 + n(rng), n(rng), 2.5 + n(rng);
    o.covariance = Matrix6::Identity() * 1e-5;
    o.common_covariance = Matrix6::Identity() * 1e-6;
    o.localizer_depth = 0;
    o.stamp_ns = 1000 + k;
    map.observe((1ULL << 32) | 1, o);
  }
  return map;
}

TEST_F(MapFile, RoundTripIsExact) {
  const TargetMap map = exampleMap();
  const std::string path = (dir_ / "map.json").string();
  ASSERT_EQ(saveMapFile(map, path), "");
  const MapLoadResult loaded = loadMapFile(path);
  ASSERT_TRUE(loaded.ok) << loaded.error;
  ASSERT_EQ(loaded.map.entries().size(), 3u);
  for (const auto& [id, e] : map.entries()) {
    const MapEntry* l = loaded.map.find(id);
    ASSERT_NE(l, nullptr);
    EXPECT_EQ(l->status, e.status);
    EXPECT_EQ(l->info.name, e.info.name);
    EXPECT_EQ(l->observation_count, e.observation_count);
    EXPECT_EQ(l->revision, e.revision);
    EXPECT_EQ(l->depth, e.depth);
    EXPECT_EQ(l->stamp_ns, e.stamp_ns);
    EXPECT_EQ(l->T_G_T.translation(), e.T_G_T.translation());
    EXPECT_LT((l->T_G_T.linear() - e.T_G_T.linear()).norm(), 1e-15);
    EXPECT_EQ(l->information, e.information);
    EXPECT_EQ(l->covariance, e.covariance);
  }
  // No temporary file is left behind.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir_)) files += entry.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST_F(MapFile, AdoptKeepsTheSurveyedPoseOfTheSite) {
  const TargetMap saved = exampleMap();
  TargetMap site;
  Pose moved = Pose::Identity();
  moved.translation() << 0.5, 0, 2.5;
  site.addSurveyed({(1ULL << 32) | 0, "ref0", "apriltag36h11", 0, 0.3, 0.3}, moved);
  site.addTarget({(1ULL << 32) | 1, "t1", "apriltag36h11", 1, 0.3, 0.3});
  site.adoptEstimates(saved);
  EXPECT_EQ(site.find((1ULL << 32) | 0)->T_G_T.translation().x(), 0.5);
  EXPECT_EQ(site.find((1ULL << 32) | 1)->observation_count, 7);
  EXPECT_EQ(site.find((2ULL << 32) | 0), nullptr);  // not on this site
}

TEST_F(MapFile, MissingFileSaysSo) {
  const MapLoadResult r = loadMapFile((dir_ / "none.json").string());
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, (dir_ / "none.json").string() + ": no such file");
}

TEST_F(MapFile, BadFieldIsNamed) {
  std::string text = mapToJson(exampleMap());
  const auto pos = text.find("\"surveyed\"");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 10, "\"lost\"");
  const MapLoadResult r = mapFromJson(text, "m.json");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("m.json: targets["), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("].status: must be"), std::string::npos) << r.error;
  EXPECT_FALSE(mapFromJson("{\"format\": 3}", "m.json").ok);
  EXPECT_FALSE(mapFromJson("not json", "m.json").ok);
}

TEST_F(MapFile, UnwritableFolderReportsTheError) {
  const std::string error = saveMapFile(exampleMap(), (dir_ / "no" / "such" / "map.json").string());
  EXPECT_NE(error.find("cannot create"), std::string::npos) << error;
}

}  // namespace
}  // namespace daisy::mapping
