// Recognition of one rendered 640x480 stereo pair (the budget: <= 20 ms on one
// core) against the 11 objects of the stereo evaluation (tools/sim/stereo_scenes.h),
// each trained from one labelled pair at the base condition: the library's
// StereoRecogniser with the fused and the thesis's rule, with and without the colour
// pre-filter. The pairs are rendered once (test rooms apart from the training ones);
// each iteration recognises the next object's pair. Reads ../shared/data in place.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "silhouette/stereo/recognise/stereo_example_maker.h"
#include "silhouette/stereo/recognise/stereo_recogniser.h"
#include "tools/sim/stereo_scenes.h"

namespace silhouette {
namespace {

struct Fixture {
  std::vector<StereoSignature> signatures;
  std::vector<StereoPair> tests;
};

const Fixture& Data() {
  static const Fixture fixture = [] {
    Fixture f;
    Result<sim::MeshCatalog> catalog = sim::MeshCatalog::LoadSharedData(SILHOUETTE_SHARED_DATA);
    if (!catalog.ok()) {
      std::fprintf(stderr, "%s\n", catalog.status().ToString().c_str());
      std::exit(1);
    }
    const sim::StereoRenderer renderer((sim::StereoRenderer::Params()));
    const StereoExampleMaker maker((StereoExampleMaker::Params()));
    const sim::StereoConditions base = *sim::StereoConditions::Step(sim::StereoCondition::kBase, 0);
    int64_t id = 0;
    for (const sim::StereoObject& o : sim::StereoObjects()) {
      Result<sim::StereoSample> train = sim::MakeStereoSample(o, base, *catalog, renderer, 1);
      Result<sim::StereoSample> test = sim::MakeStereoSample(o, base, *catalog, renderer, 50001);
      if (!train.ok() || !test.ok()) continue;
      const StereoPair train_pair{train->frame.left, train->frame.right, train->frame.calibration};
      Result<StereoExample> e = maker.Make(train_pair, train->frame.left_mask);
      if (!e.ok()) continue;  // an object without matches cannot be a class
      f.signatures.push_back(StereoSignature{++id, o.name, {*e}});
      f.tests.push_back(StereoPair{test->frame.left, test->frame.right, test->frame.calibration});
    }
    return f;
  }();
  return fixture;
}

// Args: rule (1 thesis, 2 fused), pre-filter shrink (1 = off).
void BM_RecognisePair640x480(benchmark::State& state) {
  const Fixture& f = Data();
  StereoRecogniser::Params p;
  p.rule = static_cast<StereoRule>(state.range(0));
  p.prefilter_shrink = static_cast<int>(state.range(1));
  const StereoRecogniser recogniser(p);
  std::vector<StereoClassModel> models;
  for (const StereoSignature& s : f.signatures) models.push_back(*recogniser.Prepare(s));
  size_t i = 0;
  StageTimes stages;  // summed over the iterations, reported per pair
  int measured = 0;
  for (auto _ : state) {
    Result<StereoRecognition> r = recogniser.Recognise(f.tests[i++ % f.tests.size()], models);
    if (r.ok()) {
      for (const auto& [stage, ms] : r->times.ms) stages.Add(stage, ms);
      for (const StereoCandidate& c : r->candidates) measured += c.measured;
    }
    benchmark::DoNotOptimize(r);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["classes"] = static_cast<double>(models.size());
  state.counters["measured"] = measured / n;  // classes fully measured per pair
  for (const auto& [stage, ms] : stages.ms) state.counters[stage + "_ms"] = ms / n;
}
BENCHMARK(BM_RecognisePair640x480)
    ->Args({2, 4})
    ->Args({2, 1})
    ->Args({1, 4})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace silhouette

BENCHMARK_MAIN();
