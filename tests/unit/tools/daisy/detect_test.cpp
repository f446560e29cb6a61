// `daisy detect` on the real photographs of tests/data/real-photos: its text and JSON, the drawings,
// and a clear error for each way the input can be wrong.
#include "detect.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <unistd.h>

#include "command_line.hpp"

namespace daisy::tools {
namespace {

namespace fs = std::filesystem;
const std::string kPhotos = std::string(DAISY_REAL_PHOTOS_DIR) + "/dt-apriltags/";

class Detect : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("daisy-detect-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  int run(const DetectOptions& options) {
    out_.str("");
    err_.str("");
    return runDetect(options, out_, err_);
  }
  fs::path dir_;
  std::ostringstream out_, err_;
};

TEST_F(Detect, ListsTheTagsOfAnImage) {
  DetectOptions o;
  o.inputs = {kPhotos + "test_image.png"};
  EXPECT_EQ(run(o), 0) << err_.str();
  const std::string text = out_.str();
  EXPECT_NE(text.find("test_image.png: 5 tags (640x480)"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 6) << text;
  EXPECT_EQ(text.find("pose"), std::string::npos) << "no tag size, no pose";
}

TEST_F(Detect, GivesPosesWithCovariancesAndTheRunnerUpInJson) {
  DetectOptions o;
  o.inputs = {kPhotos + "test_image_rotation_40.png", kPhotos + "test_image_rotation_0.png"};
  o.camera_info_path = kPhotos + "camera_info/rotation.yaml";
  o.tag_size_m = 0.065;
  o.json = true;
  ASSERT_EQ(run(o), 0) << err_.str();
  const auto report = nlohmann::json::parse(out_.str());
  ASSERT_EQ(report["images"].size(), 2u);
  for (const auto& image : report["images"]) {
    ASSERT_EQ(image["tags"].size(), 1u) << image.dump();
    const auto& tag = image["tags"][0];
    EXPECT_EQ(tag["corners_px"].size(), 4u);
    EXPECT_EQ(tag["corner_covariances_px2"].size(), 4u);
    const auto& pose = tag["pose"];
    ASSERT_TRUE(pose.is_object()) << tag.dump();
    EXPECT_EQ(pose["covariance"].size(), 36u);
    // The depth the corners give: focal length x tag size / the tag's longest side in pixels (the one
    // the turn about the vertical does not shorten), within 15%. With test_info.yaml's intrinsics and tag
    // size that is about 0.21 m, where its nominal pose says 0.30 m.
    const auto& c = tag["corners_px"];
    double side_px = 0;
    for (int k = 0; k < 4; ++k)
      side_px = std::max(side_px, std::hypot(c[k][0].get<double>() - c[(k + 1) % 4][0].get<double>(),
                                             c[k][1].get<double>() - c[(k + 1) % 4][1].get<double>()));
    const double depth = pose["t_C_T_m"][2].get<double>();
    EXPECT_NEAR(depth, 331.4 * 0.065 / side_px, 0.15 * depth);
    EXPECT_TRUE(pose["ambiguous"].is_boolean());
  }
  // Turned 40 degrees, the other solution fits clearly worse; it is reported with its fit either way.
  const auto& turned = report["images"][0]["tags"][0]["pose"];
  EXPECT_FALSE(turned["ambiguous"].get<bool>()) << turned.dump();
  ASSERT_TRUE(turned.contains("runner_up")) << turned.dump();
  EXPECT_GT(turned["error_ratio"].get<double>(), 1.0);
}

TEST_F(Detect, ReadsADirectoryAndDrawsEveryImage) {
  DetectOptions o;
  o.inputs = {kPhotos};
  o.draw_dir = (dir_ / "drawn").string();
  ASSERT_EQ(run(o), 0) << err_.str();
  int images = 0;
  for (const auto& entry : fs::directory_iterator(kPhotos)) images += entry.path().extension() == ".png";
  int drawn = 0;
  for (const auto& entry : fs::directory_iterator(o.draw_dir)) {
    const cv::Mat picture = cv::imread(entry.path().string(), cv::IMREAD_COLOR);
    const cv::Mat original = cv::imread(kPhotos + entry.path().filename().string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(picture.empty()) << entry.path();
    ASSERT_EQ(picture.size(), original.size()) << entry.path();
    EXPECT_GT(cv::norm(picture, original, cv::NORM_L1), 0) << "nothing drawn on " << entry.path();
    ++drawn;
  }
  EXPECT_EQ(drawn, images);
}

TEST_F(Detect, NamesWhatIsWrong) {
  DetectOptions o;
  o.inputs = {(dir_ / "missing.png").string()};
  EXPECT_EQ(run(o), 2);
  EXPECT_NE(err_.str().find("missing.png: no such file or directory"), std::string::npos) << err_.str();

  // An unreadable file is named; the other images are still reported.
  std::ofstream(dir_ / "notes.png") << "not an image";
  o.inputs = {(dir_ / "notes.png").string(), kPhotos + "test_image.png"};
  EXPECT_EQ(run(o), 1);
  EXPECT_NE(err_.str().find("notes.png: not an image OpenCV can read"), std::string::npos) << err_.str();
  EXPECT_NE(out_.str().find("test_image.png: 5 tags"), std::string::npos) << out_.str();

  o.inputs = {kPhotos + "test_image.png"};
  o.tag_size_m = 0.065;
  EXPECT_EQ(run(o), 2);
  EXPECT_NE(err_.str().find("a pose needs the camera's intrinsics"), std::string::npos) << err_.str();

  o.camera_info_path = kPhotos + "camera_info/rotation.yaml";  // 1056x792, the image is 640x480
  EXPECT_EQ(run(o), 1);
  EXPECT_NE(err_.str().find("the image is 640x480, the camera 1056x792"), std::string::npos) << err_.str();

  std::ofstream(dir_ / "bad.yaml") << "image_width: 640\nimage_height: 480\ncamera_matrix:\n  data: [1, 0, 2]\n";
  o.camera_info_path = (dir_ / "bad.yaml").string();
  EXPECT_EQ(run(o), 2);
  EXPECT_NE(err_.str().find("bad.yaml: camera_matrix.data: needs 9 numbers, has 3"), std::string::npos) << err_.str();

  o.camera_info_path.clear();
  o.scenario_path = std::string(DAISY_SCENARIO_DIR) + "/greenhouse-aisle.json";
  o.camera_id = "no-such-camera";
  EXPECT_EQ(run(o), 2);
  EXPECT_NE(err_.str().find("no camera \"no-such-camera\" (it has "), std::string::npos) << err_.str();

  o.inputs = {dir_.string()};  // no image in it
  o.scenario_path.clear();
  o.tag_size_m.reset();
  fs::remove(dir_ / "notes.png");
  EXPECT_EQ(run(o), 2);
  EXPECT_NE(err_.str().find("no image files in this directory"), std::string::npos) << err_.str();
}

TEST(DetectCommandLine, TakesTheIntrinsicsOneWay) {
  const auto parse = [](std::vector<std::string> args) {
    args.insert(args.begin(), "detect");
    return parseCommandLine(args, "/bin", DAISY_SCENARIO_DIR);
  };
  const auto ok = parse({kPhotos + "test_image.png", "--fx", "300", "--fy", "301", "--cx", "320", "--cy", "240",
                         "--distortion", "0.1,0,0,0,0", "--tag-size", "0.065", "--json"});
  ASSERT_TRUE(ok.command_line) << ok.stderr_text;
  EXPECT_EQ(ok.command_line->command, Command::kDetect);
  EXPECT_EQ(*ok.command_line->detect.fy, 301);
  EXPECT_EQ(ok.command_line->detect.distortion.size(), 5u);
  EXPECT_EQ(*ok.command_line->detect.tag_size_m, 0.065);

  const auto partial = parse({kPhotos + "test_image.png", "--fx", "300"});
  EXPECT_EQ(partial.exit_code, 2);
  EXPECT_NE(partial.stderr_text.find("--fx, --fy, --cx and --cy go together"), std::string::npos);
  const auto both = parse({kPhotos + "test_image.png", "--fx", "300", "--fy", "301", "--cx", "320", "--cy", "240",
                           "--camera-info", kPhotos + "camera_info/rotation.yaml"});
  EXPECT_NE(both.stderr_text.find("give the intrinsics one way"), std::string::npos) << both.stderr_text;
  const auto lone = parse({kPhotos + "test_image.png", "--scenario", std::string(DAISY_SCENARIO_DIR) + "/greenhouse-aisle.json"});
  EXPECT_NE(lone.stderr_text.find("--scenario and --camera go together"), std::string::npos) << lone.stderr_text;
  const auto none = parse({});
  EXPECT_EQ(none.exit_code, 2);
}

}  // namespace
}  // namespace daisy::tools
