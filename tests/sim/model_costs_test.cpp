// ModelCosts computes each frame only when asked and only as deep as asked; every cost must be the eager model
// trace's (ModelTraceBuilder) bit for bit, and match core's trace_boxes, an independent per-box tracer.
#include <gtest/gtest.h>

#include <thread>

#include "sim/model_trace.hpp"
#include "sim/trace_cost_source.hpp"
#include "uneven_model_scene.hpp"

namespace brickyard {
namespace {

constexpr std::size_t kLazy = 0;  // an eager budget nothing fits

struct Scene {
  int brick_size;
  int subsample;
  std::uint64_t camera_seed;
};

ModelTraceParams params_of(const Scene& s, CostCoefficients k = {1e-3, 2e-2, 0.5}) {
  return uneven_model_params(s.brick_size, s.subsample, k, 8, s.camera_seed);
}

class ModelCostsMatchTheEagerTrace : public testing::TestWithParam<Scene> {};

TEST_P(ModelCostsMatchTheEagerTrace, WholeBricksFromTheBrickGridWalk) {
  const ModelTraceParams p = params_of(GetParam());
  const Trace eager = model_trace(p);
  ModelCosts lazy(p, kLazy);
  ASSERT_EQ(lazy.bricks(), static_cast<std::int32_t>(eager.brick_offset.size()) - 1);
  for (std::int32_t f = 0; f < eager.frames; ++f) {
    const float* bricks = lazy.brick_costs(f);
    for (std::int32_t b = 0; b < lazy.bricks(); ++b) {
      ASSERT_EQ(bricks[b], eager.cost(f, static_cast<std::size_t>(eager.brick_offset[static_cast<std::size_t>(b)])))
          << "brick " << b << " frame " << f;
    }
  }
  EXPECT_EQ(lazy.box_frames_computed(), 0);  // whole bricks never build the box tracer
}

TEST_P(ModelCostsMatchTheEagerTrace, EveryBoxOfAFrameAskedFor) {
  const ModelTraceParams p = params_of(GetParam());
  const Trace eager = model_trace(p);
  ModelCosts lazy(p, kLazy);
  ModelBoxTracer::Scratch scratch(lazy.boxes());
  for (const std::int32_t f : {5, 2}) {
    const float* boxes = lazy.box_costs(f, scratch);
    for (std::size_t b = 0; b < eager.boxes.size(); ++b) {
      ASSERT_EQ(boxes[b], eager.cost(f, b)) << describe(eager.boxes[b]) << " frame " << f;
    }
  }
  EXPECT_EQ(lazy.box_frames_computed(), 2);
  EXPECT_EQ(lazy.brick_frames_computed(), 0);
}

// Independent of the model's cell walk: core's trace_boxes traces every box on its own.
TEST_P(ModelCostsMatchTheEagerTrace, SamplesAndRaysAreTraceBoxes) {
  const Scene s = GetParam();
  ModelCosts samples(params_of(s, {1, 0, 0}), kLazy), rays(params_of(s, {0, 1, 0}), kLazy);
  const ModelTraceParams p = params_of(s);
  const BrickGrid grid(p.volume, p.brick_size);
  const std::vector<JobBox>& boxes = samples.boxes().shape().boxes;
  std::vector<Box3> world;
  for (const JobBox& b : boxes) world.push_back(to_world(job_voxels(grid, b)));
  std::vector<RayStats> want(boxes.size());
  ModelBoxTracer::Scratch scratch(samples.boxes());
  std::int64_t seen = 0;
  for (std::int32_t f = 0; f < samples.frames(); ++f) {
    const Camera cam =
        make_camera(samples.poses()[static_cast<std::size_t>(f)], p.fov_y_deg, p.image_width, p.image_height);
    trace_boxes(cam, world, p.step, p.subsample, want);
    const float* bs = samples.brick_costs(f);
    const float* br = rays.brick_costs(f);
    const float* xs = samples.box_costs(f, scratch);
    const float* xr = rays.box_costs(f, scratch);
    for (std::size_t b = 0; b < boxes.size(); ++b) {
      ASSERT_EQ(xs[b], static_cast<float>(want[b].samples)) << describe(boxes[b]) << " frame " << f;
      ASSERT_EQ(xr[b], static_cast<float>(want[b].rays)) << describe(boxes[b]) << " frame " << f;
      if (boxes[b].depth() == 0) {
        ASSERT_EQ(bs[boxes[b].brick.index()], static_cast<float>(want[b].samples)) << describe(boxes[b]);
        ASSERT_EQ(br[boxes[b].brick.index()], static_cast<float>(want[b].rays)) << describe(boxes[b]);
      }
      seen += want[b].rays > 0;
    }
  }
  EXPECT_GT(seen, 100);  // the camera saw the volume
}

INSTANTIATE_TEST_SUITE_P(Scenes, ModelCostsMatchTheEagerTrace,
                         testing::Values(Scene{24, 1, 1}, Scene{24, 3, 2}, Scene{16, 1, 3}, Scene{64, 2, 4},
                                         Scene{13, 1, 5}));

TEST(ModelCosts, SmallModelsAreEagerAndLargeOnesLazy) {
  const ModelTraceParams p = params_of({24, 1, 1});
  EXPECT_TRUE(ModelCosts(p).eager());
  EXPECT_FALSE(ModelCosts(p, kLazy).eager());
  ModelCosts eager(p);
  eager.compute_box_frames(0, eager.frames());
  EXPECT_EQ(eager.box_frames_computed(), eager.frames());
  const Trace want = model_trace(p);
  for (std::int32_t f = 0; f < want.frames; ++f) {
    ASSERT_NE(eager.computed_box_costs(f), nullptr);
    for (std::size_t b = 0; b < want.boxes.size(); ++b) ASSERT_EQ(eager.computed_box_costs(f)[b], want.cost(f, b));
  }
}

TEST(ModelCosts, ThreadsAskingForTheSameFramesShareOneTablePerFrame) {
  const ModelTraceParams p = params_of({16, 1, 1});
  ModelCosts costs(p, kLazy);
  std::vector<const float*> a(static_cast<std::size_t>(costs.frames())), b(a.size()), ba(a.size()), bb(a.size());
  const auto ask = [&](std::vector<const float*>& boxes, std::vector<const float*>& bricks) {
    ModelBoxTracer::Scratch scratch(costs.boxes());
    for (std::int32_t f = 0; f < costs.frames(); ++f) {
      boxes[static_cast<std::size_t>(f)] = costs.box_costs(f, scratch);
      bricks[static_cast<std::size_t>(f)] = costs.brick_costs(f);
    }
  };
  std::thread t1([&] { ask(a, ba); });
  std::thread t2([&] { ask(b, bb); });
  t1.join();
  t2.join();
  EXPECT_EQ(a, b);
  EXPECT_EQ(ba, bb);
  EXPECT_EQ(costs.box_frames_computed(), costs.frames());
  EXPECT_EQ(costs.brick_frames_computed(), costs.frames());
  const Trace want = model_trace(p);
  for (std::int32_t f = 0; f < want.frames; ++f) {
    for (std::size_t k = 0; k < want.boxes.size(); ++k) ASSERT_EQ(a[static_cast<std::size_t>(f)][k], want.cost(f, k));
  }
}

// The source gives what a TraceCostSource over the eager trace gives, and computes only what a frame needs.
TEST(ModelCostSource, GivesTheEagerTracesCostsComputingOnlyWhatAFrameNeeds) {
  const ModelTraceParams p = params_of({24, 1, 1});
  const Trace eager = model_trace(p);
  const BoxIndex index(eager);
  TraceCostSource want(cost_table(eager), index, "model");
  ModelCosts costs(p, kLazy);
  ModelCostSource source(costs);
  const Camera unused = make_camera(costs.poses().front(), p.fov_y_deg, p.image_width, p.image_height);
  const BrickGrid grid(p.volume, p.brick_size);
  // Frames 0-2: whole bricks only.
  for (std::int32_t f = 0; f < 3; ++f) {
    source.begin_frame(FrameIndex(f), unused);
    want.begin_frame(FrameIndex(f), unused);
    for (std::int32_t b = 0; b < grid.brick_count(); ++b) {
      const JobBox root{BrickId(b), {0, 0, 0}, {0, 0, 0}};
      ASSERT_EQ(source.job_cost_ms(root), want.job_cost_ms(root));
    }
  }
  EXPECT_EQ(costs.brick_frames_computed(), 3);
  EXPECT_EQ(costs.box_frames_computed(), 0);
  // Frames 3-4: a frame that will ask deeper reads whole bricks from its box costs too.
  for (std::int32_t f = 3; f < 5; ++f) {
    source.begin_frame(FrameIndex(f), unused);
    source.expect_deeper_boxes();
    want.begin_frame(FrameIndex(f), unused);
    for (const JobBox& box : eager.boxes) ASSERT_EQ(source.job_cost_ms(box), want.job_cost_ms(box)) << describe(box);
  }
  EXPECT_EQ(costs.brick_frames_computed(), 3);
  EXPECT_EQ(costs.box_frames_computed(), 2);
  // Frame 4 again, whole bricks only: its box costs exist already, so no brick walk.
  source.begin_frame(FrameIndex(4), unused);
  want.begin_frame(FrameIndex(4), unused);
  const JobBox root{BrickId(1), {0, 0, 0}, {0, 0, 0}};
  EXPECT_EQ(source.job_cost_ms(root), want.job_cost_ms(root));
  EXPECT_EQ(costs.brick_frames_computed(), 3);
}

TEST(ModelCostSource, RefusesFramesAndBoxesTheModelDoesNotHave) {
  const ModelTraceParams p = params_of({24, 1, 1});
  ModelCosts costs(p, kLazy);
  ModelCostSource source(costs);
  const Camera unused = make_camera(costs.poses().front(), p.fov_y_deg, p.image_width, p.image_height);
  EXPECT_THROW(source.begin_frame(FrameIndex(costs.frames()), unused), std::invalid_argument);
  source.begin_frame(FrameIndex(0), unused);
  EXPECT_THROW(source.job_cost_ms(JobBox{BrickId(0), {5, 0, 0}, {0, 0, 0}}), std::invalid_argument);  // too deep
  EXPECT_THROW(source.job_cost_ms(JobBox{BrickId(costs.bricks()), {0, 0, 0}, {0, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(source.job_cost_ms(JobBox{BrickId(0), {0, 0, 0}, {1, 0, 0}}), std::invalid_argument);
}

}  // namespace
}  // namespace brickyard
