// brickyard camera-path: the Sec. 6 camera path for a volume.
#include <algorithm>
#include <iostream>
#include <stdexcept>

#include "core/camera.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"
#include "sim/scene.hpp"

namespace brickyard {

int cmd_camera_path(int argc, char** argv) {
  const CameraPathParams defaults = SimConfig{}.camera;  // the path that `run` and `trace` use by default
  po::options_description options("options", 120, 60);
  // One option per line reads better than what the formatter makes of the chain.
  // clang-format off
  options.add_options()
      ("frames", po::value<std::int64_t>()->default_value(defaults.frames), "frames on the path")
      ("seed", po::value<std::int64_t>()->default_value(static_cast<std::int64_t>(defaults.seed)), "path seed")
      ("volume", po::value<std::string>()->default_value("1024"), "volume size in voxels: X (a cube) or X,Y,Z")
      ("candidates", po::value<std::int64_t>()->default_value(defaults.candidates), "candidate steps per frame")
      ("max-distance", po::value<double>()->default_value(defaults.max_distance, number_text(defaults.max_distance)),
       "the eye stays within this many volume diagonals of the volume's centre")
      ("max-step", po::value<double>()->default_value(defaults.max_step, number_text(defaults.max_step)),
       "each step of eye and focus is at most this many volume diagonals")
      ("json", "print the path as one JSON document on stdout");
  // clang-format on
  const CommandSpec spec{"camera-path",
                         "[--frames N] [--seed S] [--volume X[,Y,Z]] [--candidates K] [--max-distance F] "
                         "[--max-step F] [--json]",
                         "The camera path of Sec. 6: eye and focus take farthest-point random steps; the eye stays "
                         "outside the volume, the focus inside. World coordinates are voxels, the volume spans "
                         "[0,X]x[0,Y]x[0,Z]."};
  po::variables_map vm;
  if (!parse_command_line(spec, options, nullptr, argc, argv, vm)) return 0;

  CameraPathParams params;
  params.volume = parse_volume(vm["volume"].as<std::string>(), "--volume");
  params.frames = static_cast<int>(option_int(vm, "frames", 1, 100'000'000));
  params.seed = static_cast<std::uint64_t>(option_int(vm, "seed", 0, INT64_MAX));
  params.candidates = static_cast<int>(option_int(vm, "candidates", 1, 1'000'000));
  params.max_distance = option_number(vm, "max-distance", 0.5, true);
  params.max_step = option_number(vm, "max-step", 0.0, true);
  std::vector<CameraPose> path;
  try {
    path = camera_path(params);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("brickyard camera-path: ") + e.what());
  }

  if (vm.count("json") != 0) {
    Json frames = Json::array();
    for (const CameraPose& p : path) {
      frames.push_back({{"eye", {p.eye.x, p.eye.y, p.eye.z}}, {"focus", {p.focus.x, p.focus.y, p.focus.z}}});
    }
    print_json(Json{{"frames", std::move(frames)}});
    return 0;
  }

  const Vec3 size{static_cast<double>(params.volume.x), static_cast<double>(params.volume.y),
                  static_cast<double>(params.volume.z)};
  const Vec3 centre = 0.5 * size;
  const double diagonal = length(size);
  TextTable table({"frame", "eye x", "eye y", "eye z", "focus x", "focus y", "focus z", "eye-centre / diagonal"});
  // A long path is summarised by its first and last frames; --json has every frame.
  constexpr std::size_t head = 10, tail = 5;
  for (std::size_t f = 0; f < path.size(); ++f) {
    if (path.size() > head + tail + 1 && f == head) table.add_row({"..."});
    if (path.size() > head + tail + 1 && f >= head && f < path.size() - tail) continue;
    const CameraPose& p = path[f];
    table.add_row({std::to_string(f), fixed(p.eye.x, 1), fixed(p.eye.y, 1), fixed(p.eye.z, 1), fixed(p.focus.x, 1),
                   fixed(p.focus.y, 1), fixed(p.focus.z, 1), fixed(distance(p.eye, centre) / diagonal, 3)});
  }
  table.print(std::cerr);
  double eye_step = 0, focus_step = 0, nearest = 1e300, farthest = 0;
  for (std::size_t f = 0; f < path.size(); ++f) {
    const double r = distance(path[f].eye, centre) / diagonal;
    nearest = std::min(nearest, r);
    farthest = std::max(farthest, r);
    if (f == 0) continue;
    eye_step = std::max(eye_step, distance(path[f].eye, path[f - 1].eye) / diagonal);
    focus_step = std::max(focus_step, distance(path[f].focus, path[f - 1].focus) / diagonal);
  }
  std::cerr << '\n'
            << path.size() << " frames, seed " << params.seed << "; eye-centre distance " << fixed(nearest, 3) << ".."
            << fixed(farthest, 3) << " diagonals (max " << params.max_distance << "), largest step: eye "
            << fixed(eye_step, 4) << ", focus " << fixed(focus_step, 4) << " diagonals (max " << params.max_step
            << ")\n";
  return 0;
}

}  // namespace brickyard
