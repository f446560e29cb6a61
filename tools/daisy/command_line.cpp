#include "command_line.hpp"
#include "runtime/number_checks.hpp"

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <sstream>

namespace daisy::tools {

std::string messageTypeOfTopic(const std::string& topic) {
  static const std::pair<const char*, const char*> kTopics[] = {
      {"daisy/camera/info", "CameraInfo"},   {"daisy/features", "FrameFeatures"},
      {"daisy/homography", "HomographyEstimate"}, {"daisy/vehicle/pose", "VehiclePose"},
      {"daisy/vehicle/odometry", "Odometry"},
      {"daisy/map/targets", "TargetEstimate"}, {"daisy/uav/homography", "UavHomography"}, {"daisy/uav/error", "UavError"},
      {"daisy/uav/command", "VelocityCommand"},
      {"daisy/sim/truth", "SimTruth"},       {"daisy/heartbeat", "Heartbeat"}};
  for (const auto& [name, type] : kTopics)
    if (topic == name) return type;
  const std::string prefix = "daisy/camera/", suffix = "/image";
  if (topic.size() > prefix.size() + suffix.size() && topic.compare(0, prefix.size(), prefix) == 0 &&
      topic.compare(topic.size() - suffix.size(), suffix.size(), suffix) == 0 &&
      topic.find('/', prefix.size()) == topic.size() - suffix.size())
    return "Image";
  return {};
}

ParseOutcome parseCommandLine(const std::vector<std::string>& args, const std::string& default_bin_dir,
                              const std::string& default_scenario_dir) {
  CommandLine line;
  DemoOptions& demo = line.demo;
  InspectOptions& inspect = line.inspect;
  if (const char* env = std::getenv("DAISY_DDS")) inspect.dds = env;
  if (inspect.dds.empty()) inspect.dds = "fastdds";

  CLI::App app("daisy: runs and inspects the daisy services (DESIGN.md)", "daisy");
  app.require_subcommand(1);
  CLI::App* demo_cmd = app.add_subcommand("demo", "Start every service as its own process, run a scenario, report");
  demo_cmd->add_option("kind", demo.kind, "greenhouse or mothership")->required()->check(CLI::IsMember({"greenhouse", "mothership"}));
  demo_cmd->add_option("--scenario", demo.scenario_path, "Scenario file (default: deploy/scenarios/greenhouse-aisle.json)")
      ->check(CLI::ExistingFile);
  double duration = 0;
  CLI::Option* duration_opt =
      demo_cmd->add_option("--duration", duration, "Simulated seconds to run (default: the scenario's)")->check(runtime::finitePositive());
  demo_cmd->add_option("--dds", demo.dds, "fastdds, cyclonedds or mixed (camera and feature on cyclonedds)")
      ->check(CLI::IsMember({"fastdds", "cyclonedds", "mixed"}))
      ->capture_default_str();
  std::uint32_t domain = 0;
  CLI::Option* domain_opt = demo_cmd->add_option("--domain", domain, "DDS domain id 0-232 (default: a free one)")->check(CLI::Range(0, 232));
  demo_cmd->add_option("--report", demo.report_path, "Write the JSON report here");
  demo_cmd->add_option("--estimator", demo.estimator, "Fusion's primary estimator: rig or seed")
      ->check(CLI::IsMember({"rig", "seed"}))
      ->capture_default_str();
  demo_cmd->add_option("--rate", demo.rate, "Simulated seconds per wall second")->check(runtime::finitePositive())->capture_default_str();
  demo_cmd->add_option("--bin-dir", demo.bin_dir, "Directory of the daisy-<service> executables (default: daisy's own)")
      ->check(CLI::ExistingDirectory);
  demo_cmd->add_option("--goal", demo.goal_path,
                       "mothership: the goal file (from daisy-homography --write-goal) instead of rendering it")
      ->check(CLI::ExistingFile);
  demo_cmd->add_option("--run-dir", demo.run_dir, "Keep logs and maps here (default: a temporary directory, removed)");
  demo_cmd->add_option("--log-level", demo.log_level, "The services' log level")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
  demo_cmd->add_option("--startup-timeout", demo.startup_timeout_s, "Seconds to wait for every service's heartbeat")
      ->check(runtime::finitePositive())
      ->capture_default_str();

  std::string network_file;
  auto addInspect = [&](CLI::App* cmd) {
    cmd->add_option("--dds", inspect.dds, "fastdds or cyclonedds (default: $DAISY_DDS, else fastdds)")
        ->check(CLI::IsMember({"fastdds", "cyclonedds"}));
    cmd->add_option("--domain", inspect.domain, "DDS domain id 0-232 (default: $DAISY_DOMAIN, else 0)")
        ->check(CLI::Range(0, 232))
        ->envname("DAISY_DOMAIN");
    runtime::addNetworkOptions(*cmd, inspect.network);
    cmd->add_option("--config", network_file, "Network options from a TOML file, as the services read it ($DAISY_CONFIG)")
        ->check(CLI::ExistingFile)
        ->envname("DAISY_CONFIG");
  };
  CLI::App* watch_cmd =
      app.add_subcommand("watch", "Join a running daisy system, record it, print daisy demo's summary and report");
  addInspect(watch_cmd);
  watch_cmd->add_option("--scenario", line.watch.scenario_path, "The scenario the simulator plays (for errors against its truth)")
      ->check(CLI::ExistingFile);
  double watch_duration = 0;
  CLI::Option* watch_duration_opt =
      watch_cmd->add_option("--duration", watch_duration, "Seconds to record (default: until Ctrl-C)")->check(runtime::finitePositive());
  watch_cmd->add_option("--report", line.watch.report_path, "Write the JSON report here");
  watch_cmd->add_option("--estimator", line.watch.estimator, "The fusion services' primary estimator: rig or seed")
      ->check(CLI::IsMember({"rig", "seed"}))
      ->capture_default_str();
  CLI::App* topics_cmd = app.add_subcommand("topics", "Writers and samples/s of every daisy topic");
  addInspect(topics_cmd);
  topics_cmd->add_option("--seconds", inspect.seconds, "How long to count")->check(runtime::finitePositive())->capture_default_str();
  CLI::App* echo_cmd = app.add_subcommand("echo", "Print every sample of a topic as one JSON object per line");
  echo_cmd->add_option("topic", inspect.topic, "e.g. daisy/vehicle/pose or daisy/camera/wmr1-fwd/image")->required();
  addInspect(echo_cmd);
  echo_cmd->add_option("--count", inspect.count, "Stop after this many samples (default: until Ctrl-C)");
  echo_cmd->add_option("--timeout", inspect.timeout_s, "Stop after this many seconds (default: no limit)")->check(runtime::finiteNonNegative());

  CLI::App* health_cmd = app.add_subcommand(
      "health", "Exit 0 when SERVICE's heartbeats say it works: running, taking input or publishing, not dropping most");
  health_cmd->add_option("service", inspect.service, "The service instance, as its heartbeats name it (e.g. fusion/wmr1)")
      ->required();
  addInspect(health_cmd);
  auto* health_timeout = health_cmd->add_option("--timeout", inspect.timeout_s, "Give up after this many seconds (default 10)")
                             ->check(runtime::finitePositive());
  health_cmd->add_option("--window", inspect.window_s, "Compare heartbeats at least this many seconds apart")
      ->check(runtime::finitePositive())
      ->capture_default_str();

  CLI::App* scenario_cmd = app.add_subcommand("scenario", "Scenario files");
  scenario_cmd->require_subcommand(1);
  CLI::App* generate_cmd = scenario_cmd->add_subcommand(
      "generate", "Write a random valid scenario (tags, cameras, motion and image noise drawn from the seed)");
  generate_cmd->add_option("--seed", line.generate.seed, "The same seed gives the same file")
      ->required()
      ->check(CLI::NonNegativeNumber);
  generate_cmd->add_option("--kind", line.generate.kind, "aisle, long-aisle (30 tags, one surveyed), fleet or mothership")
      ->check(CLI::IsMember({"aisle", "long-aisle", "fleet", "mothership"}))
      ->capture_default_str();
  generate_cmd->add_option("-o,--output", line.generate.output_path, "The scenario file to write (- for standard output)")
      ->required();

  CLI::App* map_cmd = app.add_subcommand("map", "The fleet's fused target map, from daisy/map/targets or a map file");
  map_cmd->require_subcommand(1);
  CLI::App* map_show_cmd = map_cmd->add_subcommand("show", "Every target of the fused map, and the records in conflict");
  CLI::App* map_digest_cmd = map_cmd->add_subcommand("digest", "The fused map's digest: equal where the records are");
  for (CLI::App* cmd : {map_show_cmd, map_digest_cmd}) {
    cmd->add_option("file", line.map.file, "A vehicle's map file (default: join the domain)")->check(CLI::ExistingFile);
    addInspect(cmd);
    cmd->add_option("--seconds", line.map.seconds, "How long to collect the records")
        ->check(runtime::finitePositive())
        ->capture_default_str();
  }

  DetectOptions& detect = line.detect;
  CLI::App* detect_cmd = app.add_subcommand(
      "detect", "Find the AprilTags in image files: corners, their covariances and, with a tag size, each pose");
  detect_cmd->add_option("images", detect.inputs, "Image files, or directories of them")->required();
  CLI::Option* info_opt = detect_cmd->add_option("--camera-info", detect.camera_info_path,
                                                 "The camera's calibration: a ROS camera_info file (YAML or JSON)")
                              ->check(CLI::ExistingFile);
  CLI::Option* scenario_opt =
      detect_cmd->add_option("--scenario", detect.scenario_path, "A scenario whose camera --camera took the images")
          ->check(CLI::ExistingFile);
  CLI::Option* camera_opt = detect_cmd->add_option("--camera", detect.camera_id, "The camera's id in --scenario");
  double fx = 0, fy = 0, cx = 0, cy = 0;
  CLI::Option* fx_opt = detect_cmd->add_option("--fx", fx, "Focal length in x [px]")->check(runtime::finitePositive());
  CLI::Option* fy_opt = detect_cmd->add_option("--fy", fy, "Focal length in y [px]")->check(runtime::finitePositive());
  CLI::Option* cx_opt = detect_cmd->add_option("--cx", cx, "Principal point x [px]")->check(runtime::finiteNonNegative());
  CLI::Option* cy_opt = detect_cmd->add_option("--cy", cy, "Principal point y [px]")->check(runtime::finiteNonNegative());
  CLI::Option* distortion_opt =
      detect_cmd->add_option("--distortion", detect.distortion, "k1,k2,p1,p2,k3 (OpenCV's), with --fx ...")
          ->delimiter(',')
          ->expected(5);
  double tag_size = 0;
  CLI::Option* tag_size_opt = detect_cmd->add_option("--tag-size", tag_size, "The black square's side [m]: gives each tag's pose")
                                  ->check(runtime::finitePositive());
  detect_cmd->add_flag("--json", detect.json, "One JSON document on standard output");
  detect_cmd->add_option("--draw", detect.draw_dir, "Write each image with outlines, ids and axes drawn into this directory");

  ParseOutcome outcome;
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    const CLI::App* which = demo_cmd->parsed()     ? demo_cmd
                            : watch_cmd->parsed()  ? watch_cmd
                            : topics_cmd->parsed() ? topics_cmd
                            : echo_cmd->parsed()   ? echo_cmd
                            : health_cmd->parsed() ? health_cmd
                            : generate_cmd->parsed() ? generate_cmd
                            : scenario_cmd->parsed() ? scenario_cmd
                            : map_show_cmd->parsed() ? map_show_cmd
                            : map_digest_cmd->parsed() ? map_digest_cmd
                            : map_cmd->parsed() ? map_cmd
                            : detect_cmd->parsed() ? detect_cmd
                                                   : &app;
    outcome.stdout_text = which->help();
    return outcome;
  } catch (const CLI::ParseError& e) {
    outcome.exit_code = 2;
    outcome.stderr_text = std::string("daisy: ") + e.what() + "\n";
    return outcome;
  }
  if (demo_cmd->parsed()) {
    line.command = Command::kDemo;
    if (duration_opt->count() > 0) demo.duration_s = duration;
    if (domain_opt->count() > 0) demo.domain = domain;
    if (demo.bin_dir.empty()) demo.bin_dir = default_bin_dir;
    if (demo.scenario_path.empty()) {
      demo.scenario_path = default_scenario_dir + "/" +
                           (demo.kind == "greenhouse" ? "greenhouse-aisle.json" : "mothership.json");
    }
  } else if (generate_cmd->parsed()) {
    line.command = Command::kGenerate;
    outcome.command_line = line;
    return outcome;
  } else if (detect_cmd->parsed()) {
    line.command = Command::kDetect;
    const auto fail = [&](const std::string& why) {
      outcome.exit_code = 2;
      outcome.stderr_text = "daisy: detect: " + why + "\n";
      return outcome;
    };
    const int pinhole = static_cast<int>(fx_opt->count() + fy_opt->count() + cx_opt->count() + cy_opt->count());
    const int sources = (info_opt->count() > 0) + (scenario_opt->count() > 0) + (pinhole > 0);
    if (sources > 1) return fail("give the intrinsics one way: --camera-info, --scenario with --camera, or --fx --fy --cx --cy");
    if (pinhole > 0 && pinhole < 4) return fail("--fx, --fy, --cx and --cy go together");
    if ((scenario_opt->count() > 0) != (camera_opt->count() > 0)) return fail("--scenario and --camera go together");
    if (distortion_opt->count() > 0 && pinhole == 0) return fail("--distortion goes with --fx --fy --cx --cy");
    if (pinhole == 4) {
      detect.fx = fx;
      detect.fy = fy;
      detect.cx = cx;
      detect.cy = cy;
    }
    if (tag_size_opt->count() > 0) detect.tag_size_m = tag_size;
    outcome.command_line = line;
    return outcome;
  } else if (watch_cmd->parsed()) {
    line.command = Command::kWatch;
    if (watch_duration_opt->count() > 0) line.watch.duration_s = watch_duration;
  } else if (map_cmd->parsed()) {
    line.command = Command::kMap;
    line.map.digest_only = map_digest_cmd->parsed();
  } else if (topics_cmd->parsed()) {
    line.command = Command::kTopics;
  } else if (health_cmd->parsed()) {
    line.command = Command::kHealth;
    if (health_timeout->count() == 0) inspect.timeout_s = 10.0;
  } else {
    line.command = Command::kEcho;
    if (messageTypeOfTopic(inspect.topic).empty()) {
      outcome.exit_code = 2;
      outcome.stderr_text = "daisy: echo: unknown topic " + inspect.topic +
                            " (daisy/camera/info, daisy/features, daisy/homography, daisy/vehicle/pose, "
                            "daisy/map/targets, daisy/uav/error, daisy/uav/command, daisy/sim/truth, daisy/heartbeat, "
                            "daisy/camera/<camera>/image)\n";
      return outcome;
    }
  }
  if (!network_file.empty()) {
    const CLI::App* cmd = watch_cmd->parsed()    ? watch_cmd
                          : topics_cmd->parsed() ? topics_cmd
                          : health_cmd->parsed() ? health_cmd
                          : map_show_cmd->parsed() ? map_show_cmd
                          : map_digest_cmd->parsed() ? map_digest_cmd
                                                 : echo_cmd;
    if (std::string problem = runtime::mergeNetworkFile(network_file, *cmd, inspect.network); !problem.empty()) {
      outcome.exit_code = 2;
      outcome.stderr_text = "daisy: " + problem + "\n";
      return outcome;
    }
  }
  if (line.command != Command::kDemo && inspect.dds != "fastdds" && inspect.dds != "cyclonedds") {
    outcome.exit_code = 2;
    outcome.stderr_text = "daisy: --dds: " + inspect.dds + " is not fastdds or cyclonedds (from $DAISY_DDS)\n";
    return outcome;
  }
  line.watch.join = inspect;
  outcome.command_line = line;
  return outcome;
}

}  // namespace daisy::tools
