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
  // Republished after a restart at the next revision: the fleet takes it over the record from before.
  EXPECT_EQ(site.find((1ULL << 32) | 1)->revision, saved.find((1ULL << 32) | 1)->revision + 1);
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

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}
void writeFile(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

TEST_F(MapFile, ADamagedOrTruncatedFileIsRefused) {
  const std::string text = mapToJson(exampleMap());
  // One digit of a position changed: every field still reads, the checksum does not match.
  std::string damaged = text;
  const auto pos = damaged.find("\"position\"");
  ASSERT_NE(pos, std::string::npos);
  const auto digit = damaged.find_first_of("123456789", pos);
  damaged[digit] = damaged[digit] == '9' ? '8' : static_cast<char>(damaged[digit] + 1);
  MapLoadResult r = mapFromJson(damaged, "m.json");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("m.json: checksum: "), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("the file is damaged"), std::string::npos) << r.error;
  for (const std::size_t keep : {text.size() / 2, text.size() - 3, std::size_t{0}})
    EXPECT_FALSE(mapFromJson(text.substr(0, keep), "m.json").ok) << keep;
  EXPECT_TRUE(mapFromJson(text, "m.json").ok);
}

TEST_F(MapFile, AFileWithoutChecksumOfTheFirstFormatStillLoads) {
  std::string text = mapToJson(exampleMap());
  text.replace(text.find("daisy-target-map/2"), 18, "daisy-target-map/1");
  const auto checksum = text.find("\"checksum\"");
  text.erase(checksum, text.find(',', checksum) + 1 - checksum);
  const MapLoadResult r = mapFromJson(text, "m.json");
  EXPECT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.map.entries().size(), 3u);
  EXPECT_FALSE(mapFromJson("{\"format\": \"daisy-target-map/3\", \"targets\": []}", "m.json").ok);
}

TEST_F(MapFile, TheSnapshotBeforeTheLastIsKept) {
  const std::string path = (dir_ / "map.json").string();
  TargetMap first = exampleMap();
  ASSERT_EQ(saveMapFile(first, path), "");
  EXPECT_FALSE(fs::exists(previousSnapshotOf(path)));
  TargetMap second = exampleMap();
  second.addTarget({(1ULL << 32) | 7, "t7", "apriltag36h11", 7, 0.3, 0.3});
  ASSERT_EQ(saveMapFile(second, path), "");
  EXPECT_EQ(readFile(path), mapToJson(second));
  EXPECT_EQ(readFile(previousSnapshotOf(path)), mapToJson(first));
}

TEST_F(MapFile, AtStartADamagedSnapshotIsSetAsideAndThePreviousOneTaken) {
  const std::string path = (dir_ / "map.json").string();
  TargetMap first = exampleMap();
  ASSERT_EQ(saveMapFile(first, path), "");
  TargetMap second = exampleMap();
  second.addTarget({(1ULL << 32) | 7, "t7", "apriltag36h11", 7, 0.3, 0.3});
  ASSERT_EQ(saveMapFile(second, path), "");
  const std::string newest = readFile(path);
  writeFile(path, newest.substr(0, newest.size() / 2));  // torn by something other than daisy

  MapStart start = loadMapForStart(path, {}, 1234);
  EXPECT_EQ(start.loaded_from, previousSnapshotOf(path));
  EXPECT_EQ(start.map.entries().size(), 3u);
  ASSERT_EQ(start.notes.size(), 1u);
  EXPECT_NE(start.notes[0].find(path + ": "), std::string::npos) << start.notes[0];
  EXPECT_NE(start.notes[0].find("set aside as " + path + ".damaged-1234"), std::string::npos) << start.notes[0];
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(readFile(path + ".damaged-1234"), newest.substr(0, newest.size() / 2));

  // Both damaged: the service starts from nothing, each named.
  writeFile(previousSnapshotOf(path), "{");
  start = loadMapForStart(path, {}, 1235);
  EXPECT_EQ(start.loaded_from, "");
  EXPECT_TRUE(start.map.entries().empty());
  EXPECT_EQ(start.notes.size(), 1u);
  // No file at all is no note.
  fs::remove_all(dir_);
  fs::create_directories(dir_);
  start = loadMapForStart(path, {}, 1236);
  EXPECT_EQ(start.loaded_from, "");
  EXPECT_TRUE(start.notes.empty());
}

TEST_F(MapFile, UnwritableFolderReportsTheError) {
  const std::string error = saveMapFile(exampleMap(), (dir_ / "no" / "such" / "map.json").string());
  EXPECT_NE(error.find("cannot create"), std::string::npos) << error;
}

}  // namespace
}  // namespace daisy::mapping
