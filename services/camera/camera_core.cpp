#include "camera/camera_core.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>
#include <system_error>

#include "runtime/ids.hpp"
#include "runtime/pose_message.hpp"
#include "runtime/localization_messages.hpp"

namespace daisy::camera {

namespace {

constexpr const char* kSourceForms = "synthetic, folder:DIR, video:FILE, device:N";

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool isImageFile(const std::filesystem::path& path) {
  static const char* const kExtensions[] = {".png", ".jpg", ".jpeg", ".bmp", ".pgm", ".ppm", ".tif", ".tiff"};
  const std::string ext = lower(path.extension().string());
  return std::any_of(std::begin(kExtensions), std::end(kExtensions), [&](const char* e) { return ext == e; });
}

/// Converts an 8-bit grey, BGR or BGRA image to the encoding; empty Mat for other types.
cv::Mat convertTo(const cv::Mat& image, Encoding encoding) {
  if (image.empty() || image.depth() != CV_8U) return {};
  cv::Mat out;
  const int channels = image.channels();
  if (encoding == Encoding::kMono8) {
    if (channels == 1) return image;
    if (channels == 3) cv::cvtColor(image, out, cv::COLOR_BGR2GRAY);
    if (channels == 4) cv::cvtColor(image, out, cv::COLOR_BGRA2GRAY);
  } else {
    if (channels == 3) return image;
    if (channels == 1) cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
    if (channels == 4) cv::cvtColor(image, out, cv::COLOR_BGRA2BGR);
  }
  return out;
}

class FolderSource : public FrameSource {
 public:
  FolderSource(std::string folder, std::vector<std::filesystem::path> files, Encoding encoding)
      : folder_(std::move(folder)), files_(std::move(files)), encoding_(encoding) {}

  std::optional<cv::Mat> read() override {
    while (next_ < files_.size()) {
      const auto& path = files_[next_++];
      cv::Mat image = convertTo(cv::imread(path.string(), cv::IMREAD_UNCHANGED), encoding_);
      if (!image.empty()) return image;
      ++unreadable_;
    }
    return std::nullopt;
  }
  std::string problem() const override { return {}; }
  std::string describe() const override {
    return "folder " + folder_ + " (" + std::to_string(files_.size()) + " images)";
  }
  std::uint64_t unreadable() const override { return unreadable_; }

 private:
  std::string folder_;
  std::vector<std::filesystem::path> files_;
  Encoding encoding_;
  std::size_t next_ = 0;
  std::uint64_t unreadable_ = 0;
};

class CaptureSource : public FrameSource {
 public:
  CaptureSource(std::string description, std::unique_ptr<cv::VideoCapture> capture, Encoding encoding, bool is_device)
      : description_(std::move(description)), capture_(std::move(capture)), encoding_(encoding), is_device_(is_device) {}

  std::optional<cv::Mat> read() override {
    cv::Mat frame;
    if (!capture_->read(frame) || frame.empty()) {
      // A file that ends is not a failure; a device that stops delivering is.
      problem_ = is_device_ ? description_ + " stopped delivering frames" : std::string();
      return std::nullopt;
    }
    cv::Mat image = convertTo(frame, encoding_);
    if (image.empty()) {
      problem_ = description_ + ": frame of unsupported type " + std::to_string(frame.type());
      return std::nullopt;
    }
    return image;
  }
  std::string problem() const override { return problem_; }
  std::string describe() const override { return description_; }
  double nativeFps() const override {
    const double fps = capture_->get(cv::CAP_PROP_FPS);
    return std::isfinite(fps) && fps > 0 && fps < 1000 ? fps : 0.0;
  }

 private:
  std::string description_;
  std::unique_ptr<cv::VideoCapture> capture_;
  Encoding encoding_;
  bool is_device_;
  std::string problem_;
};

}  // namespace

SourceParse parseSource(const std::string& text) {
  SourceParse out;
  if (text == "synthetic") {
    out.spec = SourceSpec{SourceKind::kSynthetic, {}, -1};
    return out;
  }
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  const std::string value = colon == std::string::npos ? std::string() : text.substr(colon + 1);
  if (kind != "folder" && kind != "video" && kind != "device") {
    out.problem = "--source: unknown source '" + text + "' (" + std::string(kSourceForms) + ")";
    return out;
  }
  if (colon == std::string::npos || value.empty()) {
    out.problem = "--source: '" + text + "' needs a value after '" + kind + ":' (" + std::string(kSourceForms) + ")";
    return out;
  }
  if (kind == "device") {
    const bool digits = std::all_of(value.begin(), value.end(), [](unsigned char c) { return std::isdigit(c); });
    if (!digits || value.size() > 4) {
      out.problem = "--source: device index '" + value + "' is not a number (device:N for /dev/videoN)";
      return out;
    }
    out.spec = SourceSpec{SourceKind::kDevice, {}, std::stoi(value)};
    return out;
  }
  out.spec = SourceSpec{kind == "folder" ? SourceKind::kFolder : SourceKind::kVideo, value, -1};
  return out;
}

FolderListing listFolderImages(const std::string& folder) {
  FolderListing out;
  std::error_code ec;
  if (!std::filesystem::exists(folder, ec)) {
    out.problem = "--source: folder " + folder + " does not exist";
    return out;
  }
  if (!std::filesystem::is_directory(folder, ec)) {
    out.problem = "--source: " + folder + " is not a folder";
    return out;
  }
  for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_regular_file(ec) && isImageFile(it->path())) out.files.push_back(it->path());
  }
  if (ec) {
    out.files.clear();
    out.problem = "--source: cannot read folder " + folder + ": " + ec.message();
    return out;
  }
  if (out.files.empty()) {
    out.problem = "--source: folder " + folder + " holds no image (png, jpg, jpeg, bmp, pgm, ppm, tif, tiff)";
    return out;
  }
  std::sort(out.files.begin(), out.files.end(),
            [](const auto& a, const auto& b) { return a.filename().string() < b.filename().string(); });
  return out;
}

const char* encodingName(Encoding encoding) { return encoding == Encoding::kMono8 ? "mono8" : "bgr8"; }

Encoding defaultEncoding(const scenario::Scenario& scenario) {
  const bool all_rectangles =
      !scenario.targets.empty() && std::all_of(scenario.targets.begin(), scenario.targets.end(), [](const auto& t) {
        return t.family == scenario::TargetFamily::kRectangle;
      });
  return all_rectangles ? Encoding::kBgr8 : Encoding::kMono8;
}

std::optional<CameraSetup> findCamera(const scenario::Scenario& scenario, const std::string& camera_name) {
  for (const auto& vehicle : scenario.vehicles) {
    for (const auto& camera : vehicle.cameras) {
      if (camera.id != camera_name) continue;
      CameraSetup setup;
      setup.camera_name = camera.id;
      setup.vehicle_name = vehicle.id;
      setup.camera_id = runtime::stableId(camera.id);
      setup.vehicle_id = runtime::stableId(vehicle.id);
      setup.model = camera.intrinsics;
      setup.T_V_C = camera.T_V_C;
      return setup;
    }
  }
  return std::nullopt;
}

msg::CameraInfo cameraInfoFrom(const CameraSetup& camera, std::int64_t stamp_ns) {
  return runtime::toMessage(
      localization::calibrationOf(camera.camera_id, camera.vehicle_id, camera.camera_name, camera.model, camera.T_V_C),
      stamp_ns);
}

msg::Image toImageMessage(const cv::Mat& image, Encoding encoding, const CameraSetup& camera, std::int64_t stamp_ns,
                          std::uint64_t sequence_number) {
  const cv::Mat converted = convertTo(image, encoding);
  msg::Image out;
  out.camera_id = camera.camera_id;
  out.vehicle_id = camera.vehicle_id;
  out.stamp_ns = stamp_ns;
  out.sequence_number = sequence_number;
  out.width_px = static_cast<std::uint32_t>(converted.cols);
  out.height_px = static_cast<std::uint32_t>(converted.rows);
  out.encoding = encodingName(encoding);
  const std::size_t row_bytes = static_cast<std::size_t>(converted.cols) * converted.elemSize();
  out.step_bytes = static_cast<std::uint32_t>(row_bytes);
  out.pixels.resize(row_bytes * static_cast<std::size_t>(converted.rows));
  for (int r = 0; r < converted.rows; ++r) {
    std::memcpy(out.pixels.data() + static_cast<std::size_t>(r) * row_bytes, converted.ptr(r), row_bytes);
  }
  return out;
}

std::uint64_t frameSeed(std::uint64_t camera_id, std::int64_t stamp_ns) {
  // splitmix64 finaliser of the pair: neighbouring stamps give unrelated seeds.
  std::uint64_t z = camera_id ^ (static_cast<std::uint64_t>(stamp_ns) * 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

SyntheticCamera::SyntheticCamera(const scenario::Scenario& scenario, CameraSetup camera, Encoding encoding)
    : camera_(std::move(camera)), encoding_(encoding), renderer_(scenario.targets, [&] {
        vision::RenderOptions options = vision::renderOptionsFrom(scenario.noise);
        options.format = encoding == Encoding::kMono8 ? vision::PixelFormat::kGrey8 : vision::PixelFormat::kBgr8;
        return options;
      }()) {
  for (std::size_t i = 0; i < scenario.targets.size(); ++i)
    if (scenario.targets[i].mounted()) mounted_.emplace_back(runtime::stableId(scenario.targets[i].id), i);
}

bool SyntheticCamera::isOwnTruth(const msg::SimTruth& truth) const {
  return truth.kind == msg::EntityKind::kCamera && truth.entity_id == camera_.camera_id;
}

std::optional<std::size_t> SyntheticCamera::mountedTargetOf(const msg::SimTruth& truth) const {
  if (truth.kind != msg::EntityKind::kTarget) return std::nullopt;
  for (const auto& [id, index] : mounted_)
    if (id == truth.entity_id) return index;
  return std::nullopt;
}

void SyntheticCamera::moveTarget(std::size_t index, const msg::Pose& T_G_T) {
  renderer_.setTargetPose(index, runtime::toPose(T_G_T));
}

vision::RenderedFrame SyntheticCamera::render(const msg::SimTruth& truth) {
  return renderer_.render(camera_.model, runtime::toPose(truth.T_G_E), frameSeed(camera_.camera_id, truth.stamp_ns));
}

namespace {

/// Silences OpenCV's own log while a capture is opened: a file or device that cannot be opened must give
/// one message (ours), not the backends' warnings.
class QuietOpenCV {
 public:
  QuietOpenCV() : previous_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT)) {}
  ~QuietOpenCV() { cv::utils::logging::setLogLevel(previous_); }

 private:
  cv::utils::logging::LogLevel previous_;
};

}  // namespace

std::unique_ptr<FrameSource> openFrameSource(const SourceSpec& spec, Encoding encoding, std::string& problem) {
  problem.clear();
  const QuietOpenCV quiet;
  switch (spec.kind) {
    case SourceKind::kSynthetic:
      problem = "the synthetic source renders from the simulator's truth; it is not a frame source";
      return nullptr;
    case SourceKind::kFolder: {
      FolderListing listing = listFolderImages(spec.path);
      if (!listing.problem.empty()) {
        problem = listing.problem;
        return nullptr;
      }
      return std::make_unique<FolderSource>(spec.path, std::move(listing.files), encoding);
    }
    case SourceKind::kVideo: {
      std::error_code ec;
      if (!std::filesystem::is_regular_file(spec.path, ec)) {
        problem = "--source: video file " + spec.path + " does not exist";
        return nullptr;
      }
      // FFmpeg when the build has it: GStreamer prints its own errors on a file it cannot play.
      const int api = cv::videoio_registry::hasBackend(cv::CAP_FFMPEG) ? cv::CAP_FFMPEG : cv::CAP_ANY;
      auto capture = std::make_unique<cv::VideoCapture>(spec.path, api);
      if (!capture->isOpened()) {
        problem = "--source: cannot open video " + spec.path + " (not a video OpenCV can decode)";
        return nullptr;
      }
      return std::make_unique<CaptureSource>("video " + spec.path, std::move(capture), encoding, false);
    }
    case SourceKind::kDevice: {
      auto capture = std::make_unique<cv::VideoCapture>(spec.device, cv::CAP_V4L2);
      if (!capture->isOpened()) {
        problem = "--source: cannot open device /dev/video" + std::to_string(spec.device) + " (V4L2)";
        return nullptr;
      }
      return std::make_unique<CaptureSource>("device /dev/video" + std::to_string(spec.device), std::move(capture),
                                             encoding, true);
    }
  }
  problem = "--source: unknown kind";
  return nullptr;
}

}  // namespace daisy::camera
