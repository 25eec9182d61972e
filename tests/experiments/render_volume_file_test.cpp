// brickyard render from a volume file (render.volume_file): the procedural volume written to a file renders the
// image of the procedural source, by one process and by MPI ranks; the memory check comes before the file is opened;
// a file that does not fit the scene, cannot be read or contradicts render.source is refused with one line.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "experiments/config.hpp"
#include "experiments/render_loop.hpp"
#include "gpu/volume.hpp"

namespace brickyard {
namespace {

namespace fs = std::filesystem;
using testing::expect_input_error;
using testing::read_file;
using testing::run_brickyard;
using testing::TempDir;

using json = nlohmann::ordered_json;

// experiments/render-small.json (96³ float32 shells in 27 bricks of 32³, a 96x96 image) for `frames` frames, its
// render section reading `volume_file` instead of the procedural source when given.
json render_small(int devices, const std::string& volume_file, int frames = 1) {
  json e = json::parse(read_file(fs::path(BRICKYARD_SOURCE_DIR) / "experiments" / "render-small.json"));
  e["cluster"]["devices"] = devices;
  if (devices == 1) e["cluster"]["memory_mib"] = 16;  // 27 bricks of 34³ floats on the one device
  e["camera"]["frames"] = frames;
  e["render"]["png_frames"] = json::array({0});
  if (!volume_file.empty()) {
    e["render"].erase("source");
    e["render"]["volume_file"] = volume_file;
  }
  return e;
}

// The one point and render section of render_small(1, volume_file, 2), for render_distributed.
RenderSetup one_device_setup(const std::string& volume_file) {
  const json e = render_small(1, volume_file, 2);
  RenderSetup setup;
  setup.config = expand_points(parse_experiment(e, "render-small.json", "")).at(0).config;
  setup.options = read_render_options(e["render"], JsonWhere("render-small.json") / "render");
  return setup;
}

std::vector<gpu::Image> render_images(RenderSetup setup) {
  std::vector<gpu::Image> images;
  setup.on_frame = [&](const RenderFrameResult&, const gpu::Image& image) { images.push_back(image); };
  const RenderResult r = render_distributed(setup, 0, 1);
  EXPECT_FALSE(r.refused.has_value());
  return images;
}

// render-small.json's volume: render.source shells, render.volume_seed 1 (its default), scene.voxel_bytes 4.
gpu::HostVolume render_small_volume() {
  return gpu::generate_volume({gpu::ProceduralKind::shells, 1}, {96, 96, 96}, gpu::VoxelType::float32);
}

TEST(RenderVolumeFile, TheProceduralVolumeWrittenToAFileRendersTheProceduralImagesExactly) {
  const TempDir dir;
  const std::string raw = gpu::write_volume(dir.path().string(), "shells", render_small_volume());
  const std::vector<gpu::Image> want = render_images(one_device_setup(""));
  const std::vector<gpu::Image> got = render_images(one_device_setup(raw));
  ASSERT_EQ(want.size(), 2u);
  ASSERT_EQ(got.size(), 2u);
  double alpha = 0;
  for (std::size_t f = 0; f < 2; ++f) {
    ASSERT_EQ(got[f].pixels.size(), want[f].pixels.size());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < want[f].pixels.size(); ++i) {
      const gpu::Pixel &a = want[f].pixels[i], &b = got[f].pixels[i];
      if (a.r != b.r || a.g != b.g || a.b != b.b || a.a != b.a) ++differ;
      alpha += a.a;
    }
    EXPECT_EQ(differ, 0u) << "frame " << f;
  }
  EXPECT_GT(alpha, 100.0) << "the frames must show the volume";
}

TEST(RenderVolumeFile, TheMemoryCheckRefusesBeforeTheFileIsOpenedAndAMismatchIsRefusedAfter) {
  // 27 bricks of 34³ floats on the CPU, 4.2 MB, against render.memory_mib 1. The file does not exist: the refusal,
  // not the missing file, shows that nothing was opened or read before the check.
  RenderSetup setup = one_device_setup((fs::path(::testing::TempDir()) / "absent_96x96x96_float32.raw").string());
  setup.options.memory_mib = 1;
  const RenderResult refused = render_distributed(setup, 0, 1);
  ASSERT_TRUE(refused.refused.has_value());
  EXPECT_NE(refused.refused->message.find("/render/memory_mib: expected room for the 27 bricks of rank 0"),
            std::string::npos)
      << refused.refused->message;

  // With room, a file of another extent is refused by the renderer itself, before any frame.
  const TempDir dir;
  setup.options.memory_mib = 0;
  setup.options.volume_file =
      gpu::write_volume(dir.path().string(), "small", gpu::generate_volume({}, {8, 8, 8}, gpu::VoxelType::float32));
  int frames = 0;
  setup.on_frame = [&](const RenderFrameResult&, const gpu::Image&) { ++frames; };
  try {
    (void)render_distributed(setup, 0, 1);
    FAIL() << "a file of another extent was rendered";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "/render/volume_file: expected a volume of 96x96x96 float32 voxels (scene.volume, scene.voxel_bytes 4), "
              "got 8x8x8 float32 in " +
                  setup.options.volume_file);
  }
  EXPECT_EQ(frames, 0);
}

TEST(RenderVolumeFileCli, ReadsTheFileRelativeToTheExperimentAndRendersTheProceduralFrame) {
  const TempDir dir;
  fs::create_directories(dir.path() / "exp" / "vol");
  fs::create_directories(dir.path() / "elsewhere");
  const std::string raw = gpu::write_volume((dir.path() / "exp" / "vol").string(), "shells", render_small_volume());
  ASSERT_EQ(fs::path(raw).filename(), "shells_96x96x96_float32.raw");
  const std::string from_file = dir.write("exp/file.json", render_small(1, "vol/shells_96x96x96_float32.raw").dump());
  const std::string procedural = dir.write("exp/procedural.json", render_small(1, "").dump());
  const auto out = [&](const std::string& name) { return (dir.path() / name).string(); };
  // Run from another directory: the volume file's path is the experiment file's folder's.
  const testing::CommandResult a =
      run_brickyard({"render", from_file, "--out", out("file"), "--json"}, out("elsewhere"));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const testing::CommandResult b = run_brickyard({"render", procedural, "--out", out("procedural")});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const std::string png = read_file(fs::path(out("file")) / "frame-00000.png");
  EXPECT_GT(png.size(), 1000u);
  EXPECT_TRUE(png == read_file(fs::path(out("procedural")) / "frame-00000.png")) << "the PNGs differ";
  const json config = json::parse(read_file(fs::path(out("file")) / "config.json"));
  EXPECT_EQ(config["render"]["volume_file"], raw);
  EXPECT_FALSE(config["render"].contains("source"));

#ifdef BRICKYARD_MPIEXEC
  // Two ranks, each reading only its bricks (through the detached NRRD header beside the raw file), split jobs.
  const std::string nhdr = dir.write("exp/file2.json", render_small(2, "vol/shells_96x96x96_float32.nhdr").dump());
  const std::string procedural2 = dir.write("exp/procedural2.json", render_small(2, "").dump());
  ASSERT_EQ(testing::mpirun(2, {"render", nhdr, "--out", out("file2")}, out("file2.err")), 0)
      << read_file(out("file2.err"));
  ASSERT_EQ(testing::mpirun(2, {"render", procedural2, "--out", out("procedural2")}, out("procedural2.err")), 0)
      << read_file(out("procedural2.err"));
  const std::string png2 = read_file(fs::path(out("file2")) / "frame-00000.png");
  EXPECT_GT(png2.size(), 1000u);
  EXPECT_TRUE(png2 == read_file(fs::path(out("procedural2")) / "frame-00000.png")) << "the PNGs differ";
#endif
}

TEST(RenderVolumeFileCli, AFileThatDoesNotFitTheSceneOrCannotBeReadIsRefusedWithOneLine) {
  const TempDir dir;
  const std::string raw = gpu::write_volume(dir.path().string(), "shells", render_small_volume());
  const auto refusal = [&](const json& experiment, std::vector<std::string> extra = {}) {
    const std::string file = dir.write("e.json", experiment.dump());
    std::vector<std::string> args{"render", file};
    args.insert(args.end(), extra.begin(), extra.end());
    return expect_input_error(run_brickyard(args));
  };
  const std::string at = (dir.path() / "e.json").string() + ": /render/volume_file: expected ";

  // Another voxel type than scene.voxel_bytes, another extent than scene.volume.
  EXPECT_EQ(
      refusal(render_small(1, raw), {"--set", "scene.voxel_bytes=2"}),
      at + "a volume of 96x96x96 uint16 voxels (scene.volume, scene.voxel_bytes 2), got 96x96x96 float32 in " + raw);
  const std::string small =
      gpu::write_volume(dir.path().string(), "small", gpu::generate_volume({}, {32, 32, 32}, gpu::VoxelType::float32));
  EXPECT_EQ(
      refusal(render_small(1, small)),
      at + "a volume of 96x96x96 float32 voxels (scene.volume, scene.voxel_bytes 4), got 32x32x32 float32 in " + small);

  // Missing, cut short, named unlike a volume file.
  const std::string readable = at +
                               "a readable volume file (NAME_XxYxZ_TYPE.raw, or a .nhdr or .nrrd header with raw "
                               "encoding), got ";
  const std::string missing = (dir.path() / "missing_96x96x96_float32.raw").string();
  EXPECT_EQ(refusal(render_small(1, missing)), readable + missing + ": cannot open for reading");
  fs::create_directories(dir.path() / "cut");
  const fs::path cut = dir.path() / "cut" / "shells_96x96x96_float32.raw";
  fs::copy_file(raw, cut);
  fs::resize_file(cut, 96 * 96 * 96 * 4 - 4);
  EXPECT_EQ(refusal(render_small(1, cut.string())),
            readable + cut.string() + ": expected 3538944 bytes of voxels, found 3538940");  // 96³ · 4 by hand
  const std::string unnamed = dir.write("volume.raw", "");
  EXPECT_NE(refusal(render_small(1, unnamed)).find(readable + unnamed + ": expected a raw volume named"),
            std::string::npos);

  // An output that is the file the voxels are read from (a detached header's data file), even with --force.
  fs::create_directories(dir.path() / "out");
  fs::copy_file(raw, dir.path() / "out" / "frames.csv");
  const std::string nhdr = dir.write("data_96x96x96_float32.nhdr",
                                     "NRRD0004\ntype: float\ndimension: 3\n"
                                     "sizes: 96 96 96\nencoding: raw\n"
                                     "data file: out/frames.csv\n");
  const std::string frames_csv = (dir.path() / "out" / "frames.csv").string();
  EXPECT_EQ(refusal(render_small(1, nhdr), {"--out", (dir.path() / "out").string(), "--force"}),
            "--out " + frames_csv + ": expected a file other than the input " + frames_csv + ", got that file");

  // A procedural source or seed beside the file contradicts it.
  json both = render_small(1, raw);
  both["render"]["source"] = "shells";
  EXPECT_EQ(
      refusal(both).rfind(
          (dir.path() / "e.json").string() + ": /render/source: expected no procedural source beside volume_file", 0),
      0u);
  json seeded = render_small(1, raw);
  seeded["render"]["volume_seed"] = 2;
  EXPECT_NE(refusal(seeded).find(": /render/volume_seed: expected no procedural volume_seed beside volume_file"),
            std::string::npos);
}

// --set render.KEY=VALUE sets the render section as the file would: a volume file so given replaces the file's
// procedural source (the same image as the file naming it), bad values and keys are one line naming the --set.
TEST(RenderSetCli, SetsRenderKeysAsTheFileWouldAndRefusesBadOnesNamingTheSet) {
  const TempDir dir;
  const std::string raw = gpu::write_volume(dir.path().string(), "shells", render_small_volume());
  const std::string procedural = dir.write("p.json", render_small(1, "").dump());
  const std::string named = dir.write("f.json", render_small(1, raw).dump());
  const auto out = [&](const std::string& name) { return (dir.path() / name).string(); };
  const testing::CommandResult a = run_brickyard(
      {"render", procedural, "--set", "render.volume_file=" + raw, "--set", "render.threads=2", "--out", out("a")});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const testing::CommandResult b = run_brickyard({"render", named, "--out", out("b")});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const json config = json::parse(read_file(fs::path(out("a")) / "config.json"));
  EXPECT_EQ(config["render"]["volume_file"], raw);
  EXPECT_FALSE(config["render"].contains("source"));
  EXPECT_EQ(config["render"]["threads"], 2);
  EXPECT_TRUE(read_file(fs::path(out("a")) / "frame-00000.png") == read_file(fs::path(out("b")) / "frame-00000.png"))
      << "the PNGs differ";
  // And back: a procedural source by --set replaces the file's volume_file.
  const testing::CommandResult c = run_brickyard({"render", named, "--set", "render.source=shells", "--out", out("c")});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_TRUE(read_file(fs::path(out("c")) / "frame-00000.png") == read_file(fs::path(out("b")) / "frame-00000.png"));

  const auto refusal = [&](std::vector<std::string> extra) {
    std::vector<std::string> args{"render", procedural};
    args.insert(args.end(), extra.begin(), extra.end());
    return expect_input_error(run_brickyard(args));
  };
  EXPECT_EQ(refusal({"--set", "render.threads=0"}), "--set render.threads: expected an integer in [1, 1024], got 0");
  EXPECT_EQ(refusal({"--set", "render.thread=2"}),
            "--set render.thread: expected one of source, volume_seed, volume_file, tf, ert, threads, png_frames, "
            "backend, memory_mib (did you mean threads?), got the unknown key \"thread\"");
  EXPECT_EQ(refusal({"--set", "render.volume_file=" + raw, "--set", "render.volume_seed=3"}),
            "--set render.volume_seed: expected either render.volume_file or a procedural render.volume_seed, got both "
            "(--set render.volume_file and --set render.volume_seed)");
  const std::string missing = (dir.path() / "missing_96x96x96_float32.raw").string();
  EXPECT_EQ(refusal({"--set", "render.volume_file=" + missing}),
            "--set render.volume_file: expected a readable volume file (NAME_XxYxZ_TYPE.raw, or a .nhdr or .nrrd "
            "header with raw encoding), got " +
                missing + ": cannot open for reading");
  EXPECT_EQ(refusal({"--set", "render.tf=ml,ct"}), "--set render.tf: expected one value (render runs one point)");
}

// --inject-fault names a rank and a frame of this run and nothing more, or it is refused with one line.
TEST(RenderFaultCli, AFaultOutsideTheRunOrWithTextAfterItIsRefused) {
  const TempDir dir;
  const std::string file = dir.write("p.json", render_small(1, "", 2).dump());
  const auto refusal = [&](const std::string& fault) {
    return expect_input_error(run_brickyard({"render", file, "--inject-fault", fault}));
  };
  EXPECT_EQ(
      refusal("1:0:error"),
      "--inject-fault 1:0:error: expected a rank below 1 and a frame below camera.frames (2), got rank 1, frame 0");
  EXPECT_EQ(
      refusal("0:2:kill"),
      "--inject-fault 0:2:kill: expected a rank below 1 and a frame below camera.frames (2), got rank 0, frame 2");
  const std::string usage = "--inject-fault: expected RANK:FRAME:error, RANK:FRAME:kill or RANK:FRAME:hash, got '";
  EXPECT_EQ(refusal("0:1:error junk"), usage + "0:1:error junk'");
  EXPECT_EQ(refusal("0:1:errors"), usage + "0:1:errors'");
  EXPECT_EQ(refusal("0:-1:error"), usage + "0:-1:error'");
}

}  // namespace
}  // namespace brickyard
