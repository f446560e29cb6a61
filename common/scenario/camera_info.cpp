#include "scenario/camera_info.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>
#include <yaml-cpp/yaml.h>

namespace daisy::scenario {

std::string CameraInfoLoadResult::message() const {
  if (ok()) return {};
  return file + ": " + (field.empty() ? "" : field + ": ") + problem;
}

namespace {

struct Failure {
  std::string field, problem;
};

std::vector<double> numbers(const YAML::Node& root, const std::string& key, const std::string& field) {
  const YAML::Node data = root[key] ? root[key]["data"] : YAML::Node();
  if (!data || !data.IsSequence()) throw Failure{field, "missing (a list of numbers is needed)"};
  std::vector<double> out;
  for (const YAML::Node& v : data) {
    try {
      out.push_back(v.as<double>());
    } catch (const YAML::Exception&) {
      throw Failure{field, "holds something that is not a number"};
    }
    if (!std::isfinite(out.back())) throw Failure{field, "holds a value that is not finite"};
  }
  return out;
}

int positiveInt(const YAML::Node& root, const std::string& key) {
  if (!root[key]) throw Failure{key, "missing"};
  int value = 0;
  try {
    value = root[key].as<int>();
  } catch (const YAML::Exception&) {
    throw Failure{key, "is not an integer"};
  }
  if (value < 1) throw Failure{key, "must be > 0"};
  return value;
}

geometry::CameraModel cameraOf(const YAML::Node& root) {
  if (!root.IsMap()) throw Failure{"", "is not a camera_info file (no keys)"};
  geometry::CameraModel camera;
  camera.width_px = positiveInt(root, "image_width");
  camera.height_px = positiveInt(root, "image_height");
  const std::vector<double> k = numbers(root, "camera_matrix", "camera_matrix.data");
  if (k.size() != 9) throw Failure{"camera_matrix.data", "needs 9 numbers, has " + std::to_string(k.size())};
  if (k[1] != 0 || k[3] != 0 || k[6] != 0 || k[7] != 0 || k[8] != 1)
    throw Failure{"camera_matrix.data", "is not [fx, 0, cx, 0, fy, cy, 0, 0, 1] (skew is not supported)"};
  if (!(k[0] > 0) || !(k[4] > 0)) throw Failure{"camera_matrix.data", "fx and fy must be > 0"};
  camera.fx = k[0];
  camera.cx = k[2];
  camera.fy = k[4];
  camera.cy = k[5];
  std::string model = "plumb_bob";
  if (root["distortion_model"]) model = root["distortion_model"].as<std::string>();
  if (model != "plumb_bob" && model != "rational_polynomial")
    throw Failure{"distortion_model", "\"" + model + "\" is not supported (plumb_bob or rational_polynomial)"};
  if (root["distortion_coefficients"]) {
    const std::vector<double> d = numbers(root, "distortion_coefficients", "distortion_coefficients.data");
    if (d.size() != 5 && d.size() != 8 && !d.empty())
      throw Failure{"distortion_coefficients.data", "needs 5 (or 8) numbers, has " + std::to_string(d.size())};
    for (size_t i = 5; i < d.size(); ++i)
      if (d[i] != 0)
        throw Failure{"distortion_coefficients.data", "k4..k6 are not supported (daisy's camera has k1, k2, p1, p2, k3)"};
    for (size_t i = 0; i < 5 && i < d.size(); ++i) camera.distortion[i] = d[i];
  }
  return camera;
}

}  // namespace

CameraInfoLoadResult parseCameraInfo(const std::string& text, const std::string& source_name) {
  CameraInfoLoadResult result;
  result.file = source_name;
  try {
    result.camera = cameraOf(YAML::Load(text));
  } catch (const Failure& f) {
    result.field = f.field;
    result.problem = f.problem;
  } catch (const YAML::Exception& e) {
    result.problem = "not readable as YAML or JSON: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")";
  }
  return result;
}

CameraInfoLoadResult loadCameraInfo(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    CameraInfoLoadResult result;
    result.file = path;
    result.problem = "cannot be read";
    return result;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parseCameraInfo(text.str(), path);
}

}  // namespace daisy::scenario
