// Stereo matching of one object's curve features and its 3D scale (Byeon 2010 sec.
// 3.2.3, 3.3) on the rig: 640x480, fx 535.8, 12 cm baseline. The object is 0.5 m
// across at 1.5 m; per view, range(0) features: 5/6 are views of the same 3D points
// (random angles and scales, as on a boundary), 1/6 are features only that view has.
// The case is 60 x 60; the whole pair has a 20 ms one-core budget.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <vector>

#include "silhouette/stereo/match/stereo_matcher.h"
#include "silhouette/stereo/scale/object_scale.h"

namespace silhouette {
namespace {

const StereoCalibration kRig{535.8, 535.8, 320.0, 240.0, 0.12, 640, 480};

struct Views {
  std::vector<CurveFeature> left, right;
};

Views MakeViews(int per_view) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-0.25, 0.25), z(1.4, 1.6), angle(0.3, 2.8);
  std::uniform_int_distribution<int> scale(0, 4);
  const int shared = per_view * 5 / 6;
  Views v;
  auto feature = [&](double x, double y, double a, int s) {
    CurveFeature f;
    f.point = {x, y};
    f.angle_rad = a;
    f.scale_index = s;
    return f;
  };
  for (int i = 0; i < per_view; ++i) {
    const double X = xy(rng), Y = xy(rng), Z = z(rng), a = angle(rng);
    const int s = scale(rng);
    const double u = kRig.fx * X / Z + kRig.cx, r = kRig.fx * Y / Z + kRig.cy;
    v.left.push_back(feature(u, r, a, s));
    if (i < shared) {
      v.right.push_back(feature(kRig.fx * (X - kRig.baseline_m) / Z + kRig.cx, r, a, s));
    } else {  // a feature of the right view only, somewhere on the object
      v.right.push_back(feature(u - 40 + xy(rng) * 40, r + xy(rng) * 40, angle(rng), s));
    }
  }
  std::shuffle(v.right.begin(), v.right.end(), rng);
  for (std::vector<CurveFeature>* fs : {&v.left, &v.right}) {
    const auto [lo, hi] = std::minmax_element(
        fs->begin(), fs->end(), [](const auto& a, const auto& b) { return a.point.x < b.point.x; });
    const double x0 = lo->point.x, w = hi->point.x - x0;
    for (CurveFeature& f : *fs) f.relative_column = (f.point.x - x0) / w;
  }
  return v;
}

void BM_StereoMatch(benchmark::State& state) {
  const Views v = MakeViews(static_cast<int>(state.range(0)));
  const StereoMatcher matcher({});
  size_t matches = 0;
  for (auto _ : state) {
    Result<std::vector<StereoMatch>> m = matcher.Match(v.left, v.right, kRig);
    if (!m.ok()) {
      state.SkipWithError(m.status().ToString().c_str());
      return;
    }
    matches = m->size();
    benchmark::DoNotOptimize(m);
  }
  state.counters["matches"] = static_cast<double>(matches);
}
BENCHMARK(BM_StereoMatch)->Arg(20)->Arg(60)->Arg(120)->Unit(benchmark::kMicrosecond);

void BM_ObjectScale(benchmark::State& state) {
  const Views v = MakeViews(static_cast<int>(state.range(0)));
  Result<std::vector<StereoMatch>> m = StereoMatcher({}).Match(v.left, v.right, kRig);
  if (!m.ok()) {
    state.SkipWithError(m.status().ToString().c_str());
    return;
  }
  const ObjectScale scale({});
  for (auto _ : state) {
    Result<ObjectScaleMeasurement> d = scale.Measure(*m);
    benchmark::DoNotOptimize(d);
  }
  state.counters["matches"] = static_cast<double>(m->size());
}
BENCHMARK(BM_ObjectScale)->Arg(20)->Arg(60)->Arg(120)->Unit(benchmark::kMicrosecond);

// The stage as the recogniser runs it: match, then the scale.
void BM_MatchAndScale60(benchmark::State& state) {
  const Views v = MakeViews(60);
  const StereoMatcher matcher({});
  const ObjectScale scale({});
  double d = 0;
  for (auto _ : state) {
    Result<std::vector<StereoMatch>> m = matcher.Match(v.left, v.right, kRig);
    Result<ObjectScaleMeasurement> s = scale.Measure(*m);
    d = s.ok() ? s->scale_m : -1;
    benchmark::DoNotOptimize(s);
  }
  state.counters["scale_m"] = d;
}
BENCHMARK(BM_MatchAndScale60)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace silhouette

BENCHMARK_MAIN();
