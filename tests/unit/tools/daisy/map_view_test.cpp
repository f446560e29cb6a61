#include "map_view.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <fstream>
#include <unistd.h>

#include "mapping/map_file.hpp"

namespace daisy::tools {
namespace {

using mapping::ExternalEstimate;
using mapping::Matrix6;
using mapping::Pose;

Pose at(double x) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, 0, 2.5);
  return T;
}

ExternalEstimate record(std::uint64_t source, double x, double sigma_m) {
  ExternalEstimate e;
  e.source_id = source;
  e.status = mapping::TargetStatus::kCalibrated;
  e.T_G_T = at(x);
  e.covariance = Matrix6::Identity() * sigma_m * sigma_m;
  e.observation_count = 6;
  e.revision = 2;
  return e;
}

/// A temporary folder, removed at the end.
struct TempDir {
  std::string path;
  TempDir() {
    char t[] = "/tmp/daisy-map-view-XXXXXX";
    path = ::mkdtemp(t);
  }
  ~TempDir() { std::system(("rm -rf " + path).c_str()); }
};

TEST(MapView, ShowsEveryTargetAndNamesTheRecordsInConflict) {
  NamedFusedMap fused;
  fused.names[1] = "a01";
  fused.map.insert(1, record(0x10, 1.000, 0.002));
  fused.map.insert(1, record(0x11, 1.001, 0.002));
  fused.map.insert(1, record(0x12, 1.300, 0.002));
  fused.map.insert(2, record(0x10, 2.0, 0.002));
  const std::string text = formatFusedMap(fused);
  EXPECT_EQ(text.rfind(mapping::digestToHex(fused.map.digest()) + " 2 targets, 4 records, 1 in conflict\n", 0), 0u) << text;
  EXPECT_NE(text.find("a01                  calibrated"), std::string::npos) << text;
  EXPECT_NE(text.find("2 fused, 1 in conflict"), std::string::npos) << text;
  EXPECT_NE(text.find("0000000000000002     calibrated"), std::string::npos) << text;  // no name: the id
  EXPECT_NE(text.find("a01: source 0000000000000012 (calibrated, 6 observations, revision 2) is 299.5 mm"), std::string::npos)
      << text;
  EXPECT_EQ(formatDigest(fused.map), mapping::digestToHex(fused.map.digest()) + " 2 targets, 4 records, 1 in conflict\n");
}

TEST(MapView, ReadsAMapFileAndSaysWhyOneDoesNotLoad) {
  TempDir dir;
  mapping::TargetMap map;
  mapping::TargetInfo info{(1ULL << 32) | 3, "t3", "apriltag36h11", 3, 0.3, 0.3};
  map.addSurveyed(info, at(0.5));
  map.addTarget(mapping::TargetInfo{(1ULL << 32) | 4, "t4", "apriltag36h11", 4, 0.3, 0.3});
  const std::string path = dir.path + "/map.json";
  ASSERT_EQ(mapping::saveMapFile(map, path), "");
  const MapFileView view = fusedMapFromFile(path);
  ASSERT_TRUE(view.ok) << view.error;
  EXPECT_EQ(view.fused.map.targets().size(), 1u);  // t4 has no estimate
  const std::string text = formatFusedMap(view.fused);
  EXPECT_NE(text.find("t3                   surveyed"), std::string::npos) << text;

  std::ofstream(dir.path + "/torn.json") << "{\"format\": \"daisy-target-map/2\", \"targ";
  const MapFileView torn = fusedMapFromFile(dir.path + "/torn.json");
  EXPECT_FALSE(torn.ok);
  EXPECT_NE(torn.error.find("torn.json"), std::string::npos) << torn.error;
}

}  // namespace
}  // namespace daisy::tools
