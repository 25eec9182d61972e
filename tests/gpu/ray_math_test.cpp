#include <gtest/gtest.h>

#include <vector>

#include "core/camera.hpp"
#include "core/cost_model.hpp"
#include "core/rng.hpp"
#include "gpu/ray_math.hpp"
#include "gpu/render.hpp"

namespace brickyard::gpu {
namespace {

V3<double> v3(Vec3 a) { return {a.x, a.y, a.z}; }

TEST(PixelRayDir, IsCoreCamerasRayDirBitForBitInDouble) {
  for (const CameraPose& pose : {CameraPose{{-300, 120, 40}, {64, 64, 64}}, CameraPose{{10, 20, 900}, {11, 21, 5}},
                                 CameraPose{{500, -80, 64}, {0, 128, 30}}}) {
    const Camera cam = make_camera(pose, 37.0, 61, 40);
    const RayCamera<double> rc = to_ray_camera<double>(cam);
    for (int py : {0, 7, 20, 39}) {
      for (int px : {0, 13, 30, 60}) {
        const Vec3 want = cam.ray_dir(px, py);
        const V3<double> got = pixel_ray_dir(rc, px, py);
        EXPECT_EQ(got.x, want.x);
        EXPECT_EQ(got.y, want.y);
        EXPECT_EQ(got.z, want.z);
      }
    }
  }
}

TEST(RayBox, AgreesWithCoresSlabTestIncludingZeroDirectionComponents) {
  Rng rng(7);
  const Box3 box{{16, 0, 32}, {32, 16, 48}};
  int hits = 0;
  for (int i = 0; i < 20000; ++i) {
    // Origins and directions on a coarse lattice, so rays lie in the box's face planes and have zero components.
    Vec3 o{static_cast<double>(rng.below(7)) * 8 - 8, static_cast<double>(rng.below(5)) * 8 - 8,
           static_cast<double>(rng.below(9)) * 8 - 8};
    Vec3 d{static_cast<double>(rng.below(3)) - 1, static_cast<double>(rng.below(3)) - 1,
           static_cast<double>(rng.below(3)) - 1};
    if (d == Vec3{}) continue;
    double t0 = 0, t1 = 0, u0 = 0, u1 = 0;
    const bool want = intersect_ray_box(o, d, box, t0, t1);
    const bool got = ray_box(v3(o), v3(d), v3(box.lo), v3(box.hi), u0, u1);
    ASSERT_EQ(got, want) << "o=(" << o.x << "," << o.y << "," << o.z << ") d=(" << d.x << "," << d.y << "," << d.z
                         << ")";
    if (want) {
      ++hits;
      EXPECT_EQ(u0, t0);
      EXPECT_EQ(u1, t1);
    }
  }
  EXPECT_GT(hits, 500);
}

TEST(RayBox, ARayInsideASharedFaceBelongsToExactlyOneOfTheTwoBoxes) {
  // Two boxes sharing the plane x = 16; a ray along +y lying in that plane.
  const V3<double> o{16, -5, 8}, d{0, 1, 0};
  double a0, a1, b0, b1;
  const bool in_low = ray_box(o, d, V3<double>{0, 0, 0}, V3<double>{16, 16, 16}, a0, a1);
  const bool in_high = ray_box(o, d, V3<double>{16, 0, 0}, V3<double>{32, 16, 16}, b0, b1);
  EXPECT_FALSE(in_low);
  EXPECT_TRUE(in_high);
  EXPECT_EQ(b0, 5.0);
  EXPECT_EQ(b1, 21.0);
  // Zero components in two axes, on the upper faces: outside (half-open [lo, hi)).
  EXPECT_FALSE(ray_box(V3<double>{32, -5, 16}, d, V3<double>{16, 0, 0}, V3<double>{32, 16, 16}, b0, b1));
}

TEST(RayBox, ABoxBehindTheEyeOrOnlyTouchedAtAnEdgeIsAMiss) {
  double t0, t1;
  EXPECT_FALSE(ray_box(V3<double>{0, 0, 50}, V3<double>{0, 0, 1}, V3<double>{-1, -1, 0}, V3<double>{1, 1, 10}, t0, t1));
  // The diagonal ray through the edge (x = 10, y = 0) of the box only touches it.
  EXPECT_FALSE(
      ray_box(V3<double>{0, 10, 5}, V3<double>{1, -1, 0}, V3<double>{10, 0, 0}, V3<double>{20, 10, 10}, t0, t1));
}

template <class R>
int samples_in(V3<R> o, V3<R> d, V3<R> lo, V3<R> hi, R inv_step) {
  R t0, t1;
  if (!ray_box(o, d, lo, hi, t0, t1)) return 0;
  int k0, k1;
  lattice_range(t0, t1, inv_step, k0, k1);
  return k1 - k0;
}

template <class R>
void expect_partition_adds_up() {
  Rng rng(11);
  const R inv_step = R(1) / R(0.7);
  for (int i = 0; i < 3000; ++i) {
    const V3<R> o{static_cast<R>(rng.uniform(-40, 80)), static_cast<R>(rng.uniform(-40, 80)), static_cast<R>(-30)};
    const V3<R> target{static_cast<R>(rng.uniform(0, 48)), static_cast<R>(rng.uniform(0, 48)),
                       static_cast<R>(rng.uniform(0, 48))};
    V3<R> d = target - o;
    const R len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    d = d * (R(1) / len);
    const int whole = samples_in(o, d, V3<R>{0, 0, 0}, V3<R>{48, 48, 48}, inv_step);
    int parts = 0;
    for (int a = 0; a < 48; a += 16) {
      for (int b = 0; b < 48; b += 12) {
        for (int c = 0; c < 48; c += 20) {
          parts +=
              samples_in(o, d, V3<R>{R(a), R(b), R(c)}, V3<R>{R(a + 16), R(b + 12), R(std::min(c + 20, 48))}, inv_step);
        }
      }
    }
    ASSERT_EQ(parts, whole);
  }
}

TEST(Lattice, SamplesOfBoxesThatPartitionABoxAddUpExactlyInDouble) { expect_partition_adds_up<double>(); }
TEST(Lattice, SamplesOfBoxesThatPartitionABoxAddUpExactlyInFloat) { expect_partition_adds_up<float>(); }

TEST(Lattice, CountsTheSamplesWithTEnterAtMostTkBelowTExit) {
  int k0, k1;
  lattice_range(2.0, 5.0, 1.0, k0, k1);  // t = 2, 3, 4
  EXPECT_EQ(k0, 2);
  EXPECT_EQ(k1, 5);
  lattice_range(2.5, 5.2, 2.0, k0, k1);  // step 0.5: t = 2.5 .. 5.0
  EXPECT_EQ(k1 - k0, 6);
}

TEST(Compositing, FrontToBackAccumulationMatchesTheOverOperatorByHand) {
  Rgba<double> acc{0, 0, 0, 0};
  double t = 1;
  composite_sample(acc, t, Rgba<double>{0.5, 0, 0, 0.5});
  composite_sample(acc, t, Rgba<double>{0, 0.2, 0, 0.4});
  EXPECT_DOUBLE_EQ(acc.r, 0.5);
  EXPECT_DOUBLE_EQ(acc.g, 0.1);
  EXPECT_DOUBLE_EQ(t, 0.3);
  // The same two samples as two sub-images blended front to back.
  Rgba<double> front{0.5, 0, 0, 0.5};
  blend_under(front, Rgba<double>{0, 0.2, 0, 0.4});
  EXPECT_DOUBLE_EQ(front.g, 0.1);
  EXPECT_DOUBLE_EQ(front.a, 0.7);
}

struct Tex {
  double operator()(int i, int j, int k) const { return i + 10.0 * j + 100.0 * k; }
};

TEST(Trilinear, InterpolatesBetweenVoxelCentresAtHalfIntegerCoordinates) {
  EXPECT_DOUBLE_EQ(trilinear<double>(Tex{}, 1.5, 2.5, 3.5), 1 + 20 + 300);
  // A linear function is reproduced exactly anywhere between centres.
  EXPECT_DOUBLE_EQ(trilinear<double>(Tex{}, 1.75, 2.25, 3.9), 1.25 + 17.5 + 340);
}

TEST(TransferFunctionLookup, InterpolatesBetweenEntriesAndClampsOutsideZeroToOne) {
  const TransferFunction tf = make_transfer_function("ramp", 1.0);
  const Rgba<double> mid = tf_lookup<double>(tf.table.data(), 0.5);
  const double half_step = 0.5 * (tf.table[127].w + tf.table[128].w);
  EXPECT_NEAR(mid.a, half_step, 1e-9);
  EXPECT_EQ(tf_lookup<double>(tf.table.data(), -1.0).a, tf.table[0].w);
  EXPECT_DOUBLE_EQ(tf_lookup<double>(tf.table.data(), 2.0).a, tf.table[255].w);
}

TEST(TransferFunctionLookup, ThePairsTableTheKernelsReadGivesTheSameResultBitForBit) {
  Rng rng(7);
  for (const char* name : {"ct", "ml", "ramp"}) {
    const TransferFunction tf = make_transfer_function(name, 0.5);
    const auto pairs = tf_pairs(tf);
    for (int i = 0; i < kTfEntries; ++i) {
      EXPECT_EQ(pairs[2 * i].w, tf.table[i].w);
      EXPECT_EQ(pairs[2 * i + 1].w, i + 1 < kTfEntries ? tf.table[i + 1].w - tf.table[i].w : 0.f);
    }
    // Every 16-bit level, each entry's own value, the ends, values outside [0, 1] and random ones.
    std::vector<float> values{0.f, 1.f, -0.25f, 1.25f, 0.999999f};
    for (int v = 0; v <= 65535; ++v) values.push_back(static_cast<float>(v) / 65535.f);
    for (int i = 0; i < kTfEntries; ++i) values.push_back(static_cast<float>(i) / (kTfEntries - 1));
    for (int n = 0; n < 10000; ++n) values.push_back(static_cast<float>(rng.uniform(-0.1, 1.1)));
    int differing = 0;
    for (const float v : values) {
      const Rgba<float> a = tf_lookup<float>(tf.table.data(), v), b = tf_lookup_pairs<float>(pairs.data(), v);
      differing += a.r != b.r || a.g != b.g || a.b != b.b || a.a != b.a;
    }
    EXPECT_EQ(differing, 0) << name << ": " << values.size() << " values";
  }
}

// a = 1 + 2^-12: a·a = 1 + 2^-11 + 2^-24 needs 25 bits, so the unfused product rounds (to even) to 1 + 2^-11 and
// a·a − (1 + 2^-11) is 0, where the fused operation keeps the 2^-24.
TEST(MultiplyAdd, FusesExactlyWhenBuiltWithBrickyardFmaAndOtherwiseRoundsTheProduct) {
  const float a = 1.f + 0x1p-12f, c = -(1.f + 0x1p-11f);
#if defined(BRICKYARD_FMA)
  EXPECT_EQ(madd_r(a, a, c), 0x1p-24f);
#else
  EXPECT_EQ(madd_r(a, a, c), 0.f);
#endif
  const V3<float> p = ray_point(V3<float>{c, 1.f, -2.f}, V3<float>{a, 0.5f, 0.25f}, a);
  EXPECT_EQ(p.x, madd_r(a, a, c));
  EXPECT_EQ(p.y, 1.f + 0.5f * a);
  EXPECT_EQ(p.z, -2.f + 0.25f * a);
}

TEST(TransferFunction, CorrectsOpacityForTheStep) {
  const TransferFunction one = make_transfer_function("ramp", 1.0);
  const TransferFunction half = make_transfer_function("ramp", 0.5);
  // Two half steps through the same value absorb what one whole step does.
  const double a1 = one.table[200].w, a2 = half.table[200].w;
  EXPECT_NEAR(1 - (1 - a2) * (1 - a2), a1, 1e-6);
  EXPECT_THROW(make_transfer_function("nope", 1.0), std::invalid_argument);
  EXPECT_THROW(make_transfer_function("ct", 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace brickyard::gpu
