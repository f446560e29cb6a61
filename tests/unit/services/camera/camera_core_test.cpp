#include "camera/camera_core.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "runtime/ids.hpp"
#include "scenario/loader.hpp"
#include "scenario/truth.hpp"
#include "sim/sim_core.hpp"

namespace daisy::camera {
namespace {

namespace fs = std::filesystem;

scenario::Scenario loadScenarioFile(const std::string& name) {
  auto loaded = scenario::loadScenario(std::string(DAISY_SCENARIO_DIR) + "/" + name);
  EXPECT_TRUE(loaded.ok()) << loaded.message();
  return *loaded.scenario;
}

/// A temporary folder removed with its content.
class TempFolder {
 public:
  TempFolder() {
    std::string pattern = (fs::temp_directory_path() / "daisy-camera-test-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) std::abort();
    path_ = pattern;
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// An 8x6 grey image filled with `level`.
cv::Mat flat(int level, int width = 8, int height = 6) { return cv::Mat(height, width, CV_8UC1, cv::Scalar(level)); }

TEST(ParseSource, AcceptsTheFourForms) {
  auto s = parseSource("synthetic");
  ASSERT_TRUE(s.spec);
  EXPECT_EQ(s.spec->kind, SourceKind::kSynthetic);
  s = parseSource("folder:/data/run 1");
  ASSERT_TRUE(s.spec);
  EXPECT_EQ(s.spec->kind, SourceKind::kFolder);
  EXPECT_EQ(s.spec->path, "/data/run 1");
  s = parseSource("video:clip:2.mp4");
  ASSERT_TRUE(s.spec);
  EXPECT_EQ(s.spec->kind, SourceKind::kVideo);
  EXPECT_EQ(s.spec->path, "clip:2.mp4");
  s = parseSource("device:3");
  ASSERT_TRUE(s.spec);
  EXPECT_EQ(s.spec->kind, SourceKind::kDevice);
  EXPECT_EQ(s.spec->device, 3);
}

TEST(ParseSource, RejectsUnknownKindsAndMissingValuesWithAMessage) {
  auto s = parseSource("webcam");
  EXPECT_FALSE(s.spec);
  EXPECT_EQ(s.problem, "--source: unknown source 'webcam' (synthetic, folder:DIR, video:FILE, device:N)");
  s = parseSource("");
  EXPECT_FALSE(s.spec);
  EXPECT_NE(s.problem.find("unknown source"), std::string::npos);
  s = parseSource("folder:");
  EXPECT_FALSE(s.spec);
  EXPECT_EQ(s.problem, "--source: 'folder:' needs a value after 'folder:' (synthetic, folder:DIR, video:FILE, device:N)");
  s = parseSource("video");
  EXPECT_FALSE(s.spec);
  EXPECT_NE(s.problem.find("needs a value"), std::string::npos);
  s = parseSource("device:zero");
  EXPECT_FALSE(s.spec);
  EXPECT_EQ(s.problem, "--source: device index 'zero' is not a number (device:N for /dev/videoN)");
  s = parseSource("device:-1");
  EXPECT_FALSE(s.spec);
  EXPECT_FALSE(parseSource("Synthetic").spec);
}

TEST(FolderSource, ListsImagesSortedByNameAndSkipsOtherFiles) {
  TempFolder dir;
  for (const char* name : {"frame_010.png", "frame_002.png", "frame_001.PNG", "a.jpg"}) {
    ASSERT_TRUE(cv::imwrite((dir.path() / name).string(), flat(100)));
  }
  std::ofstream(dir.path() / "notes.txt") << "not an image";
  fs::create_directory(dir.path() / "sub.png");  // a folder with an image's name
  const FolderListing listing = listFolderImages(dir.path().string());
  ASSERT_TRUE(listing.problem.empty()) << listing.problem;
  std::vector<std::string> names;
  for (const auto& f : listing.files) names.push_back(f.filename().string());
  EXPECT_EQ(names, (std::vector<std::string>{"a.jpg", "frame_001.PNG", "frame_002.png", "frame_010.png"}));
}

TEST(FolderSource, NamesAMissingEmptyOrNonFolderSource) {
  TempFolder dir;
  EXPECT_EQ(listFolderImages((dir.path() / "nope").string()).problem,
            "--source: folder " + (dir.path() / "nope").string() + " does not exist");
  EXPECT_NE(listFolderImages(dir.path().string()).problem.find("holds no image"), std::string::npos);
  std::ofstream(dir.path() / "file.png") << "x";
  EXPECT_NE(listFolderImages((dir.path() / "file.png").string()).problem.find("is not a folder"), std::string::npos);
  std::string problem;
  EXPECT_EQ(openFrameSource(SourceSpec{SourceKind::kFolder, (dir.path() / "nope").string(), -1}, Encoding::kMono8,
                            problem),
            nullptr);
  EXPECT_NE(problem.find("does not exist"), std::string::npos);
}

TEST(FolderSource, ReadsFramesInNameOrderThenEnds) {
  TempFolder dir;
  // Written out of order; the level tells which file a frame came from.
  ASSERT_TRUE(cv::imwrite((dir.path() / "img3.png").string(), flat(30)));
  ASSERT_TRUE(cv::imwrite((dir.path() / "img1.png").string(), flat(10)));
  ASSERT_TRUE(cv::imwrite((dir.path() / "img2.png").string(), flat(20)));
  std::ofstream(dir.path() / "img2b.png") << "corrupt";  // undecodable: skipped and counted
  cv::Mat colour(6, 8, CV_8UC3, cv::Scalar(40, 40, 40));
  ASSERT_TRUE(cv::imwrite((dir.path() / "img4.png").string(), colour));
  std::string problem;
  auto source = openFrameSource(SourceSpec{SourceKind::kFolder, dir.path().string(), -1}, Encoding::kMono8, problem);
  ASSERT_NE(source, nullptr) << problem;
  std::vector<int> levels;
  while (auto frame = source->read()) {
    ASSERT_EQ(frame->type(), CV_8UC1);
    levels.push_back(frame->at<std::uint8_t>(0, 0));
  }
  EXPECT_EQ(levels, (std::vector<int>{10, 20, 30, 40}));
  EXPECT_EQ(source->unreadable(), 1u);
  EXPECT_TRUE(source->problem().empty());
  EXPECT_NE(source->describe().find("5 images"), std::string::npos);
}

TEST(VideoSource, NamesAMissingOrUndecodableFile) {
  TempFolder dir;
  std::string problem;
  EXPECT_EQ(openFrameSource(SourceSpec{SourceKind::kVideo, (dir.path() / "none.mp4").string(), -1}, Encoding::kMono8,
                            problem),
            nullptr);
  EXPECT_EQ(problem, "--source: video file " + (dir.path() / "none.mp4").string() + " does not exist");
  std::ofstream(dir.path() / "junk.avi") << "this is not a video";
  EXPECT_EQ(openFrameSource(SourceSpec{SourceKind::kVideo, (dir.path() / "junk.avi").string(), -1}, Encoding::kMono8,
                            problem),
            nullptr);
  EXPECT_NE(problem.find("cannot open video"), std::string::npos);
}

TEST(VideoSource, ReadsEveryFrameOfAFileThenEnds) {
  TempFolder dir;
  const std::string path = (dir.path() / "clip.avi").string();
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 15.0, cv::Size(64, 48), true);
  if (!writer.isOpened()) GTEST_SKIP() << "this OpenCV build cannot write MJPG/AVI";
  for (int i = 0; i < 5; ++i) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(40 * i, 40 * i, 40 * i)));
  writer.release();
  std::string problem;
  auto source = openFrameSource(SourceSpec{SourceKind::kVideo, path, -1}, Encoding::kMono8, problem);
  ASSERT_NE(source, nullptr) << problem;
  EXPECT_NEAR(source->nativeFps(), 15.0, 1e-6);
  std::vector<int> levels;
  while (auto frame = source->read()) {
    ASSERT_EQ(frame->type(), CV_8UC1);
    ASSERT_EQ(frame->cols, 64);
    levels.push_back(frame->at<std::uint8_t>(24, 32));
  }
  ASSERT_EQ(levels.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(levels[i], 40 * i, 3) << "frame " << i;  // JPEG rounding
  EXPECT_TRUE(source->problem().empty());  // a file that ends is not a failure
}

TEST(DeviceSource, NamesADeviceThatCannotBeOpened) {
  std::string problem;
  EXPECT_EQ(openFrameSource(SourceSpec{SourceKind::kDevice, {}, 97}, Encoding::kMono8, problem), nullptr);
  EXPECT_EQ(problem, "--source: cannot open device /dev/video97 (V4L2)");
}

TEST(CameraSetup, FindsTheCameraAndItsVehicle) {
  const auto s = loadScenarioFile("aisle-a.json");
  const auto camera = findCamera(s, "wmr1-rev");
  ASSERT_TRUE(camera);
  EXPECT_EQ(camera->vehicle_name, "wmr1");
  EXPECT_EQ(camera->camera_id, runtime::stableId("wmr1-rev"));
  EXPECT_EQ(camera->vehicle_id, runtime::stableId("wmr1"));
  EXPECT_FALSE(findCamera(s, "wmr1"));
  EXPECT_FALSE(findCamera(s, "nope"));
}

TEST(CameraInfo, CarriesIntrinsicsDistortionAndMounting) {
  const auto s = loadScenarioFile("aisle-a.json");
  const auto camera = *findCamera(s, "wmr1-rev");
  const msg::CameraInfo info = cameraInfoFrom(camera, 42);
  EXPECT_EQ(info.camera_id, camera.camera_id);
  EXPECT_EQ(info.vehicle_id, camera.vehicle_id);
  EXPECT_EQ(info.camera_name, "wmr1-rev");
  EXPECT_EQ(info.stamp_ns, 42);
  EXPECT_EQ(info.width_px, 640u);
  EXPECT_EQ(info.height_px, 480u);
  EXPECT_EQ(info.fx_px, 600.0);
  EXPECT_EQ(info.cy_px, 240.0);
  EXPECT_EQ(info.distortion, (std::vector<double>{-0.05, 0.01, 0, 0, 0}));
  EXPECT_NEAR(info.T_V_C.position_m[0], -0.15, 1e-12);
  const auto& q = info.T_V_C.quaternion_wxyz;
  const Eigen::Matrix3d R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
  EXPECT_LT((R - camera.T_V_C.linear()).norm(), 1e-9);
}

TEST(ImageMessage, PacksGreyAndColourRowsWithoutPadding) {
  const auto s = loadScenarioFile("aisle-a.json");
  const auto camera = *findCamera(s, "wmr1-fwd");
  cv::Mat grey(3, 5, CV_8UC1);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 5; ++c) grey.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(10 * r + c);
  const cv::Mat roi = cv::Mat(cv::Mat::zeros(10, 10, CV_8UC1))(cv::Rect(1, 1, 5, 3));  // padded rows
  grey.copyTo(roi);
  const msg::Image mono = toImageMessage(roi, Encoding::kMono8, camera, 7, 3);
  EXPECT_EQ(mono.encoding, "mono8");
  EXPECT_EQ(mono.width_px, 5u);
  EXPECT_EQ(mono.height_px, 3u);
  EXPECT_EQ(mono.step_bytes, 5u);
  EXPECT_EQ(mono.stamp_ns, 7);
  EXPECT_EQ(mono.sequence_number, 3u);
  EXPECT_EQ(mono.camera_id, camera.camera_id);
  EXPECT_EQ(mono.vehicle_id, camera.vehicle_id);
  ASSERT_EQ(mono.pixels.size(), 15u);
  EXPECT_EQ(mono.pixels[5 * 2 + 4], 24);
  const msg::Image bgr = toImageMessage(roi, Encoding::kBgr8, camera, 7, 3);
  EXPECT_EQ(bgr.encoding, "bgr8");
  EXPECT_EQ(bgr.step_bytes, 15u);
  ASSERT_EQ(bgr.pixels.size(), 45u);
  EXPECT_EQ(bgr.pixels[15 * 2 + 3 * 4 + 1], 24);
}

TEST(Encoding, ColourOnlyWhenEveryTargetIsARectangle) {
  EXPECT_EQ(defaultEncoding(loadScenarioFile("aisle-a.json")), Encoding::kMono8);
  EXPECT_EQ(defaultEncoding(loadScenarioFile("greenhouse-rectangles.json")), Encoding::kBgr8);
}

TEST(FrameSeed, DependsOnCameraAndStamp) {
  EXPECT_EQ(frameSeed(1, 100), frameSeed(1, 100));
  EXPECT_NE(frameSeed(1, 100), frameSeed(1, 101));
  EXPECT_NE(frameSeed(1, 100), frameSeed(2, 100));
}

TEST(SyntheticCamera, RendersAtTheTruthsPoseWithSeedFromIdAndStamp) {
  const auto s = loadScenarioFile("aisle-a.json");
  const auto camera = *findCamera(s, "wmr1-fwd");
  SyntheticCamera synthetic(s, camera, Encoding::kMono8);
  sim::SimCore core(s, 1'000'000'000);
  const auto truths = core.truthAt(sim::Tick{2'000'000'000, {sim::CameraRef{0, 0}}});
  const msg::SimTruth& own = truths.back();
  ASSERT_TRUE(synthetic.isOwnTruth(own));
  EXPECT_FALSE(synthetic.isOwnTruth(truths[s.targets.size()]));  // the vehicle
  msg::SimTruth other = own;
  other.entity_id = runtime::stableId("wmr1-rev");
  EXPECT_FALSE(synthetic.isOwnTruth(other));

  const vision::RenderedFrame frame = synthetic.render(own);
  ASSERT_EQ(frame.image.type(), CV_8UC1);
  ASSERT_EQ(frame.image.cols, 640);
  // The pose is the truth's: the same as the renderer at the trajectory's camera pose with the seed.
  vision::RenderOptions options = vision::renderOptionsFrom(s.noise);
  vision::Renderer renderer(s.targets, options);
  const auto T_G_C = scenario::cameraPoseAt(s.vehicles[0], s.vehicles[0].cameras[0], 2.0);
  const vision::RenderedFrame expected = renderer.render(camera.model, T_G_C, frameSeed(camera.camera_id, own.stamp_ns));
  EXPECT_EQ(cv::norm(frame.image, expected.image, cv::NORM_INF), 0.0);
  ASSERT_FALSE(frame.targets.empty());
  for (std::size_t i = 0; i < frame.targets.size(); ++i) {
    for (int k = 0; k < 4; ++k) {
      EXPECT_LT((frame.targets[i].corners_px[k] - expected.targets[i].corners_px[k]).norm(), 1e-6);
    }
  }
  // Another stamp, another noise; the same stamp, the same image.
  msg::SimTruth later = own;
  later.stamp_ns += 1;
  EXPECT_GT(cv::norm(synthetic.render(later).image, frame.image, cv::NORM_L1), 0.0);
  EXPECT_EQ(cv::norm(synthetic.render(own).image, frame.image, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace daisy::camera
