#include "tools/eval/stereo_evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <mutex>
#include <ostream>
#include <sstream>

#include "silhouette/descriptors/shape_context.h"
#include "silhouette/stereo/recognise/stereo_example_maker.h"
#include "silhouette/stereo/recognise/stereo_recogniser.h"
#include "tools/eval/parallel.h"
#include "tools/eval/progress.h"
#include "tools/eval/range_examples.h"
#include "tools/eval/stereo_truth.h"
#include "tools/sim/stereo_scenes.h"

namespace silhouette::eval {
namespace {

// One seed per room; the splits' rooms, and the training, test, negative and validation
// rooms of a split, never meet. The test split's rooms are its second draw (seed + 1):
// the first draw's rooms were looked into for a decision on 2026-12-25 and are history
// (docs/EVALUATION_STEREO.md).
enum RoomKind : uint64_t {
  kTrainRoom = 0,
  kTestRoom = 1,
  kNegativeRoom = 2,
  kValidationRoom = 3,
  kValidationNegativeRoom = 4,
};
uint64_t RoomSeed(const StereoEvalOptions& o, RoomKind kind, uint64_t index) {
  const uint64_t draw = o.split == sim::StereoSplit::kTest ? o.seed + 1 : o.seed;
  return ((draw * 2 + static_cast<uint64_t>(o.split)) * 8 + kind) * 1000000 + index;
}

enum Answerer { kThesisRule = 0, kFusedRule = 1, kShapeContext = 2, kAnswerers = 3 };
const char* const kAnswererNames[kAnswerers] = {"thesis", "fused", "shape context"};

struct TestJob {
  int object = 0;
  sim::StereoConditions conditions;
  int pair = 0;
  uint64_t room = 0;      // the seed of its room
  bool negative = false;  // the room without its object
};

struct TestResult {
  Status status;
  int answer[kAnswerers] = {-1, -1, -1};  // object index answered, -1 none
  double ms[kAnswerers] = {0, 0, 0};
  double render_ms = 0;
  bool scale_measured = false;
  double d = 0, distance_m = 0, extent_m = 0;
  bool silhouette_measured = false;
  double silhouette = 0;
  double truth_scale = 0;    // VisibleExtent of the object
  std::string fused_status;  // Recognise()'s error, if any
  std::vector<StereoCandidate> fused_candidates;
};

std::vector<cv::Point2f> ToFloat(const std::vector<cv::Point>& points) {
  return std::vector<cv::Point2f>(points.begin(), points.end());
}

StereoPair PairOf(const sim::StereoSample& s) {
  return StereoPair{s.frame.left, s.frame.right, s.frame.calibration};
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

// `silhouette`: the silhouette scale against the truth, else the thesis's D; every
// positive pair within 2 m, an unmeasured one as an infinite error.
ScaleError Summarise(const std::string& name, const std::vector<const TestResult*>& results,
                     bool silhouette) {
  ScaleError e;
  e.object = name;
  std::vector<double> errors, measured;
  for (const TestResult* r : results) {
    if (r->truth_scale <= 0 || r->distance_m > 2.0) continue;
    const bool ok = silhouette ? r->silhouette_measured : r->scale_measured;
    const double d = silhouette ? r->silhouette : r->d;
    errors.push_back(ok ? 100 * std::abs(d - r->truth_scale) / r->truth_scale
                        : std::numeric_limits<double>::infinity());
    e.mean_distance_m += r->distance_m;
    e.mean_truth_d_m += r->truth_scale;
    e.true_extent_m += r->extent_m;
    if (!ok) continue;
    measured.push_back(errors.back());
    e.mean_d_m += d;
  }
  e.pairs = static_cast<int>(errors.size());
  e.measured = static_cast<int>(measured.size());
  if (e.pairs == 0) return e;
  e.mean_distance_m /= e.pairs;
  e.mean_truth_d_m /= e.pairs;
  e.true_extent_m /= e.pairs;
  if (e.measured > 0) e.mean_d_m /= e.measured;
  e.median_percent = Percentile(errors, 0.5);
  e.p90_percent = Percentile(errors, 0.9);
  e.measured_median_percent = Percentile(measured, 0.5);
  e.measured_p90_percent = Percentile(measured, 0.9);
  e.within_3_percent =
      std::count_if(errors.begin(), errors.end(), [](double x) { return x <= 3.0; }) /
      static_cast<double>(e.pairs);
  return e;
}

// Commas and newlines would break a CSV field.
std::string CsvText(std::string s) {
  for (char& c : s) {
    if (c == ',' || c == '\n' || c == '"') c = ';';
  }
  return s;
}

Status WriteCandidatesCsv(const std::string& path, const std::vector<TestJob>& jobs,
                          const std::vector<TestResult>& results,
                          const std::vector<const sim::StereoObject*>& objects,
                          const std::vector<StereoClassModel>& models,
                          const std::vector<int>& object_of_model) {
  std::ofstream out(path);
  if (!out) return Status::InvalidArgument("candidates_csv: cannot write '" + path + "'");
  out << "pair,object,negative,condition,step,room,answer,class,measured,scale_m,train_scale_m,"
         "error_p,"
         "silhouette_scale_m,train_silhouette_scale_m,silhouette_error_p,"
         "colour_similarity,shape_similarity,score,accepted,background_cut,relief_step_fraction,"
         "relief_disparity_px,"
         "flat,why_not\n";
  for (size_t i = 0; i < jobs.size(); ++i) {
    const TestResult& r = results[i];
    const std::string head =
        std::to_string(i) + "," + objects[jobs[i].object]->name + "," +
        (jobs[i].negative ? "1," : "0,") + sim::StereoConditionName(jobs[i].conditions.condition) +
        "," + std::to_string(jobs[i].conditions.step) + "," + std::to_string(jobs[i].pair) + "," +
        (r.answer[kFusedRule] < 0 ? std::string("none") : objects[r.answer[kFusedRule]]->name);
    if (!r.fused_status.empty()) {
      out << head << ",,0,0,0,100,0,0,100,0,0,0,0,0,-1,0,0," << CsvText(r.fused_status) << "\n";
    }
    for (const StereoCandidate& c : r.fused_candidates) {
      const StereoClassModel& m = models[c.model];
      out << head << "," << objects[object_of_model[c.model]]->name << "," << c.measured << ","
          << c.scale_m << "," << m.train_scale_m << "," << c.error_p << "," << c.silhouette_scale_m
          << "," << m.train_silhouette_scale_m << "," << c.silhouette_error_p << ","
          << c.colour_similarity << "," << c.shape_similarity << "," << c.score << "," << c.accepted
          << "," << c.background_cut << "," << c.relief_step_fraction << ","
          << c.relief_disparity_px << "," << c.flat << "," << CsvText(c.why_not) << "\n";
    }
  }
  return out.good() ? Status::Ok()
                    : Status::Internal("candidates_csv: write to '" + path + "' failed");
}

}  // namespace

Status StereoEvalOptions::Validate() const {
  if (data_dir.empty()) return Status::InvalidArgument("data_dir: empty");
  if (split != sim::StereoSplit::kDevelopment && split != sim::StereoSplit::kTest) {
    return Status::InvalidArgument("split: unknown value");
  }
  if (train_pairs < 1) return Status::InvalidArgument("train_pairs: must be >= 1");
  if (pairs_per_step < 1) return Status::InvalidArgument("pairs_per_step: must be >= 1");
  if (steps < 1 || steps > sim::kStereoConditionSteps) {
    return Status::InvalidArgument("steps: must be in [1, 10]");
  }
  if (shape_context_samples < 10) {
    return Status::InvalidArgument("shape_context_samples: must be >= 10");
  }
  if (threads < 1) return Status::InvalidArgument("threads: must be >= 1");
  if (negatives_per_object < 0 || negatives_per_object > 100) {
    return Status::InvalidArgument("negatives_per_object: must be in [0, 100]");
  }
  if (fit_rooms < 0 || fit_rooms > 20)
    return Status::InvalidArgument("fit_rooms: must be in [0, 20]");
  if (fit_rooms > 0 && split != sim::StereoSplit::kDevelopment) {
    return Status::InvalidArgument(
        "fit_rooms: the fused weights are fitted on the development split only");
  }
  if (!write_fit.empty() && fit_rooms == 0) {
    return Status::InvalidArgument("write_fit: needs fit_rooms > 0");
  }
  if (pairs_per_step > 20) return Status::InvalidArgument("pairs_per_step: must be <= 20");
  return Status::Ok();
}

std::string FusedRuleFitHeader(const FusedFit& fit, const StereoEvalOptions& o) {
  char buf[512];
  std::string command_line = "silhouette-eval stereo --split development --seed " +
                             std::to_string(o.seed) + " --train-pairs " +
                             std::to_string(o.train_pairs) + " --steps " + std::to_string(o.steps) +
                             " --negatives " + std::to_string(o.negatives_per_object) +
                             " --fit-rooms " + std::to_string(o.fit_rooms);
  for (const std::string& name : o.objects) command_line += " --object " + name;
  for (const std::string& name : o.conditions) command_line += " --condition " + name;
  command_line += " --write-fit " + o.write_fit;
  std::ostringstream h;
  h << "// The fused rule's fitted weights (StereoRecogniser::Params), written by\n"
       "//   "
    << command_line
    << "\n"
       "// from recognitions of the development split's validation rooms (neither training\n"
       "// nor test rooms; tools/eval/stereo_evaluation.h). Do not edit by hand: rerun the\n"
       "// command and commit this file with its report (docs/results/stereo_fit.md).\n";
  std::snprintf(buf, sizeof(buf),
                "// Validation: %d of %d pairs correct (%d with the weights before the fit).\n",
                fit.correct, fit.pairs, fit.base_correct);
  h << buf << "#pragma once\n\nnamespace silhouette::fitted {\n\n"
    << "struct FusedRuleWeights {\n"
       "  double weight_scale, weight_colour, weight_shape, error_p_scale, max_error_p, "
       "min_score;\n};\n\n";
  std::snprintf(buf, sizeof(buf),
                "inline constexpr FusedRuleWeights kFusedRule = {%.2f, %.2f, %.2f, %.1f, %.1f, "
                "%.2f};\n",
                fit.params.weight_scale, fit.params.weight_colour, fit.params.weight_shape,
                fit.params.error_p_scale, fit.params.max_error_p_fused, fit.params.min_score);
  h << buf << "\n}  // namespace silhouette::fitted\n";
  return h.str();
}

Result<StereoEvalReport> RunStereoEvaluation(const StereoEvalOptions& options,
                                             std::ostream* progress_out) {
  SILHOUETTE_RETURN_IF_ERROR(options.Validate());
  const auto start = std::chrono::steady_clock::now();
  Progress progress(progress_out);
  SILHOUETTE_ASSIGN_OR_RETURN(const sim::MeshCatalog catalog,
                              sim::MeshCatalog::LoadSharedData(options.data_dir));
  std::vector<const sim::StereoObject*> objects;
  if (options.objects.empty()) {
    for (const sim::StereoObject& o : sim::StereoObjects(options.split)) objects.push_back(&o);
  } else {
    for (const std::string& name : options.objects) {
      const sim::StereoObject* o = sim::FindStereoObject(name, options.split);
      if (o == nullptr) return Status::InvalidArgument("objects: unknown object '" + name + "'");
      objects.push_back(o);
    }
  }
  std::vector<sim::StereoCondition> conditions;
  if (options.conditions.empty()) {
    conditions = sim::ThesisStereoConditions();
  } else {
    for (const std::string& name : options.conditions) {
      Result<sim::StereoCondition> c = sim::ParseStereoCondition(name);
      if (!c.ok()) return c.status().WithPrefix("conditions");
      conditions.push_back(*c);
    }
  }
  StereoEvalReport report;
  for (const auto* o : objects) report.objects.push_back(o->name);
  for (sim::StereoCondition c : conditions)
    report.conditions.push_back(sim::StereoConditionName(c));

  const sim::StereoRenderer renderer((sim::StereoRenderer::Params()));
  const StereoExampleMaker maker((StereoExampleMaker::Params()));
  SILHOUETTE_ASSIGN_OR_RETURN(const sim::StereoConditions base,
                              sim::StereoConditions::Step(sim::StereoCondition::kBase, 0));
  auto render = [&](const TestJob& job) {
    sim::StereoSceneParams scene;
    scene.omit_object = job.negative;
    return sim::MakeStereoSample(*objects[job.object], job.conditions, catalog, renderer, job.room,
                                 scene);
  };

  // Training: labelled pairs at the base condition, in their own rooms.
  const int n_train = static_cast<int>(objects.size()) * options.train_pairs;
  std::vector<Result<StereoExample>> trained(n_train, Status::Internal("not run"));
  std::vector<double> extent(objects.size(), 0);
  ParallelFor(n_train, options.threads, [&](int i) {
    const int o = i / options.train_pairs, k = i % options.train_pairs;
    Result<sim::StereoSample> s =
        render(TestJob{o, base, k, RoomSeed(options, kTrainRoom, static_cast<uint64_t>(i))});
    trained[i] =
        s.ok() ? maker.Make(PairOf(*s), s->frame.left_mask) : Result<StereoExample>(s.status());
    if (s.ok() && k == 0) extent[o] = s->true_scale_m;
  });
  std::vector<StereoSignature> signatures(objects.size());
  for (size_t o = 0; o < objects.size(); ++o) {
    signatures[o].class_id = static_cast<int64_t>(o) + 1;
    signatures[o].class_name = objects[o]->name;
    for (int k = 0; k < options.train_pairs; ++k) {
      Result<StereoExample>& e = trained[o * options.train_pairs + k];
      if (e.ok()) {
        report.training_scales[objects[o]->name].emplace_back(e->scale_m, e->silhouette_scale_m);
        signatures[o].examples.push_back(std::move(e).value());
      } else {
        report.training_failures.push_back(objects[o]->name + " pair " + std::to_string(k) + ": " +
                                           e.status().ToString());
      }
    }
    report.training_examples[objects[o]->name] = static_cast<int>(signatures[o].examples.size());
    report.training_extent_m[objects[o]->name] = extent[o];
  }
  StereoRecogniser::Params thesis_params, fused_params;
  thesis_params.rule = StereoRule::kThesis;
  fused_params.rule = StereoRule::kFused;
  const StereoRecogniser thesis(thesis_params), fused(fused_params);
  std::vector<StereoClassModel> models;
  std::vector<int> object_of_model;
  for (size_t o = 0; o < objects.size(); ++o) {
    if (signatures[o].examples.empty()) continue;
    SILHOUETTE_ASSIGN_OR_RETURN(StereoClassModel m, fused.Prepare(signatures[o]));
    models.push_back(std::move(m));
    object_of_model.push_back(static_cast<int>(o));
  }
  if (models.empty()) return Status::FailedPrecondition("no object gave a training example");
  progress.Line("trained " + std::to_string(models.size()) + " of " +
                std::to_string(objects.size()) + " objects");
  auto model_of_object = [&](int object) {
    for (size_t m = 0; m < models.size(); ++m) {
      if (object_of_model[m] == object) return static_cast<int>(m);
    }
    return -1;
  };

  // Tests: every condition's chosen steps, pairs_per_step rooms each; then the rooms
  // without their object, under the object's test conditions in turn.
  std::vector<TestJob> jobs;
  for (size_t o = 0; o < objects.size(); ++o) {
    const size_t first = jobs.size();
    for (sim::StereoCondition c : conditions) {
      const std::vector<sim::StereoConditions> steps = sim::StereoConditions::Steps(c);
      for (int s = 0; s < options.steps; ++s) {
        const int step =
            options.steps == 1 ? 0 : s * (static_cast<int>(steps.size()) - 1) / (options.steps - 1);
        for (int j = 0; j < options.pairs_per_step; ++j) {
          jobs.push_back(TestJob{static_cast<int>(o), steps[step], j,
                                 RoomSeed(options, kTestRoom, jobs.size())});
        }
      }
    }
    const size_t positives = jobs.size() - first;
    for (int k = 0; k < options.negatives_per_object && positives > 0; ++k) {
      TestJob job = jobs[first + (k * positives) / options.negatives_per_object];
      job.pair = k;
      job.negative = true;
      job.room = RoomSeed(options, kNegativeRoom, o * 1000 + k);
      jobs.push_back(job);
    }
  }
  if (options.fit_rooms > 0) {
    // Validation pairs: the test steps (and the negatives) in rooms of their own,
    // recognised by the fused rule once; the weights are fitted on their candidates.
    std::vector<TestJob> fit_jobs;
    for (const TestJob& job : jobs) {
      if (job.pair != 0 && !job.negative) continue;
      for (int j = 0; j < options.fit_rooms; ++j) {
        TestJob f = job;
        f.pair = j;
        f.room = RoomSeed(options, job.negative ? kValidationNegativeRoom : kValidationRoom,
                          fit_jobs.size());
        fit_jobs.push_back(f);
      }
    }
    std::vector<FitPair> fit_pairs(fit_jobs.size());
    std::vector<Status> fit_status(fit_jobs.size());
    ParallelFor(static_cast<int>(fit_jobs.size()), options.threads, [&](int i) {
      Result<sim::StereoSample> s = render(fit_jobs[i]);
      if (!s.ok()) {
        fit_status[i] = s.status();
        return;
      }
      fit_pairs[i].true_model = fit_jobs[i].negative ? -1 : model_of_object(fit_jobs[i].object);
      Result<StereoRecognition> rec = fused.Recognise(PairOf(*s), models);
      if (rec.ok()) fit_pairs[i].candidates = std::move(rec->candidates);
    });
    for (const Status& st : fit_status) {
      if (!st.ok()) return st.WithPrefix("validation pair");
    }
    report.fused_fit = FitFusedWeights(fit_pairs, fused_params);
    report.fitted = true;
    progress.Line("fitted the fused rule on " + std::to_string(fit_pairs.size()) +
                  " validation pairs");
    if (!options.write_fit.empty()) {
      std::ofstream out(options.write_fit);
      out << FusedRuleFitHeader(report.fused_fit, options);
      if (!out.good()) {
        return Status::InvalidArgument("write_fit: cannot write '" + options.write_fit + "'");
      }
    }
  }
  const ShapeContextMatcher::Params sc_params{.samples = options.shape_context_samples};
  const ShapeContextMatcher shape_context(sc_params);
  const ColourSegmenter segmenter((ColourSegmenter::Params()));
  const StereoMeasurer measurer((StereoMeasurer::Params()));
  std::vector<TestResult> results(jobs.size());
  std::mutex done_mu;
  int done = 0;
  ParallelFor(static_cast<int>(jobs.size()), options.threads, [&](int i) {
    const TestJob& job = jobs[i];
    TestResult& r = results[i];
    const double t0 = ThreadCpuMs();
    Result<sim::StereoSample> s = render(job);
    r.render_ms = ThreadCpuMs() - t0;
    if (!s.ok()) {
      r.status = s.status();
      return;
    }
    const StereoPair pair = PairOf(*s);
    // The image noise, once per pair for the shape-context baseline (timed with it) and
    // the scale truth below; the recognisers estimate it themselves, as the server does.
    StereoPairPrep prep;
    const StereoRecogniser* rules[2] = {&thesis, &fused};
    for (int a = 0; a < 2; ++a) {
      const double t = ThreadCpuMs();
      Result<StereoRecognition> rec = rules[a]->Recognise(pair, models);
      r.ms[a] = ThreadCpuMs() - t;
      if (rec.ok() && rec->answer >= 0) {
        r.answer[a] = object_of_model[rec->candidates[rec->answer].model];
      }
      if (a == kFusedRule) {
        if (rec.ok()) {
          r.fused_candidates = rec->candidates;
        } else {
          r.fused_status = rec.status().ToString();
        }
      }
    }
    {
      // Shape context: the nearest training outline among the classes whose colours
      // segment an object.
      const double t = ThreadCpuMs();
      prep = measurer.PreparePair(pair);
      double best = 0;
      for (size_t m = 0; m < models.size(); ++m) {
        Result<ColourSegmentation> seg =
            segmenter.Segment(pair.left, models[m].colour, prep.left_sigma);
        if (!seg.ok()) continue;
        for (const StereoExample& e : signatures[object_of_model[m]].examples) {
          Result<double> d = shape_context.Distance(ToFloat(seg->boundary), ToFloat(e.boundary));
          if (d.ok() && (r.answer[kShapeContext] < 0 || *d < best)) {
            best = *d;
            r.answer[kShapeContext] = object_of_model[m];
          }
        }
      }
      r.ms[kShapeContext] = ThreadCpuMs() - t;
    }
    // The 3D scale under the true class's colours, against the visible object's truth.
    const int m = job.negative ? -1 : model_of_object(job.object);
    if (m >= 0) {
      r.distance_m = s->distance_m;
      r.extent_m = s->true_scale_m;
      r.truth_scale =
          VisibleExtent(s->frame.left_mask, cv::Mat1f(s->frame.left_disparity), pair.calibration);
      // The silhouette scale as the fused rule measured the true class (cut free of its
      // background where it looked leaked); D as the thesis's chain measures it.
      for (const StereoCandidate& c : r.fused_candidates) {
        if (c.model == m && c.measured) {
          r.silhouette_measured = true;
          r.silhouette = c.silhouette_scale_m;
        }
      }
      Result<StereoMeasurement> mm = measurer.Measure(pair, models[m].colour, nullptr, prep);
      if (mm.ok()) {
        if (mm->thesis_status.ok()) {
          r.scale_measured = true;
          r.d = mm->scale.scale_m;
        }
      }
    }
    std::lock_guard<std::mutex> lock(done_mu);
    if (++done % 100 == 0) {
      progress.Line(std::to_string(done) + "/" + std::to_string(jobs.size()) + " test pairs");
    }
  });

  report.tables.resize(kAnswerers);
  for (int a = 0; a < kAnswerers; ++a) report.tables[a].rule = kAnswererNames[a];
  std::map<std::string, std::vector<const TestResult*>> by_object;
  double render_ms = 0, ms[kAnswerers] = {0, 0, 0};
  for (size_t i = 0; i < jobs.size(); ++i) {
    const TestResult& r = results[i];
    if (!r.status.ok()) return r.status.WithPrefix("test pair " + std::to_string(i));
    const std::string& object = objects[jobs[i].object]->name;
    const std::string condition = sim::StereoConditionName(jobs[i].conditions.condition);
    for (int a = 0; a < kAnswerers; ++a) {
      Outcome o;
      if (jobs[i].negative) {
        (r.answer[a] < 0 ? o.correct : o.false_positive) = 1;
        report.tables[a].negatives.Add(o);
      } else {
        if (r.answer[a] < 0) {
          o.false_negative = 1;
        } else if (r.answer[a] == jobs[i].object) {
          o.correct = 1;
        } else {
          o.false_positive = 1;
        }
        report.tables[a].cells[object][condition].Add(o);
        report.tables[a].overall.Add(o);
      }
      ms[a] += r.ms[a];
    }
    if (jobs[i].negative && r.answer[kFusedRule] >= 0) {
      ++report.fused_object_free_answers[objects[r.answer[kFusedRule]]->name];
    } else if (!jobs[i].negative && r.answer[kFusedRule] != jobs[i].object) {
      const int loss = static_cast<int>(ClassifyFusedLoss(
          r.fused_candidates, models, model_of_object(jobs[i].object), fused.params()));
      ++report.fused_losses[loss];
      if (r.answer[kFusedRule] >= 0) ++report.fused_losses_false_positive[loss];
    }
    render_ms += r.render_ms;
    if (!jobs[i].negative) by_object[object].push_back(&r);
  }
  report.negative_pairs = report.tables[0].negatives.total();
  report.test_pairs = static_cast<int>(jobs.size()) - report.negative_pairs;
  const double n = std::max<double>(1, jobs.size());
  report.render_ms = render_ms / n;
  report.recognise_ms_thesis = ms[kThesisRule] / n;
  report.recognise_ms_fused = ms[kFusedRule] / n;
  report.shape_context_ms = ms[kShapeContext] / n;
  std::vector<const TestResult*> all;
  for (const std::string& name : report.objects) {
    report.scale_errors.push_back(Summarise(name, by_object[name], false));
    report.silhouette_scale_errors.push_back(Summarise(name, by_object[name], true));
    all.insert(all.end(), by_object[name].begin(), by_object[name].end());
  }
  report.scale_overall = Summarise("all", all, false);
  report.silhouette_scale_overall = Summarise("all", all, true);
  if (!options.candidates_csv.empty()) {
    SILHOUETTE_RETURN_IF_ERROR(WriteCandidatesCsv(options.candidates_csv, jobs, results, objects,
                                                  models, object_of_model));
  }
  report.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

std::string FormatStereoMarkdown(const StereoEvalReport& r, const StereoEvalOptions& options) {
  std::ostringstream md;
  char buf[256];
  auto pct = [&](int part, int total) {
    std::snprintf(buf, sizeof(buf), "%.1f", total > 0 ? 100.0 * part / total : 0.0);
    return std::string(buf);
  };
  md << "### Table 4.1 on rendered pairs, " << sim::StereoSplitName(options.split) << " split\n\n";
  md << r.test_pairs << " test pairs: " << r.objects.size() << " objects x " << r.conditions.size()
     << " conditions x " << options.steps << " steps x " << options.pairs_per_step
     << " pairs, each in its own room; training " << options.train_pairs
     << " labelled pairs per object at the base condition, in other rooms; and " << r.negative_pairs
     << " pairs of rooms without their object (" << options.negatives_per_object
     << " per object; right when no class is answered).\n\n";
  for (const RuleTable& t : r.tables) {
    md << "#### " << t.rule << "\n\n| object |";
    for (const std::string& c : r.conditions) md << " " << c << " correct / fp / fn (%) |";
    md << " all correct (%) |\n|---|";
    for (size_t i = 0; i <= r.conditions.size(); ++i) md << "---|";
    md << "\n";
    for (const std::string& o : r.objects) {
      md << "| " << o << " |";
      Outcome sum;
      for (const std::string& c : r.conditions) {
        auto it = t.cells.find(o);
        const Outcome cell = it == t.cells.end()   ? Outcome{}
                             : it->second.count(c) ? it->second.at(c)
                                                   : Outcome{};
        md << " " << pct(cell.correct, cell.total()) << " / "
           << pct(cell.false_positive, cell.total()) << " / "
           << pct(cell.false_negative, cell.total()) << " |";
        sum.Add(cell);
      }
      md << " " << pct(sum.correct, sum.total()) << " |\n";
    }
    md << "| **overall** |";
    for (const std::string& c : r.conditions) {
      Outcome cond;
      for (const auto& [o, row] : t.cells) {
        if (row.count(c)) cond.Add(row.at(c));
      }
      md << " " << pct(cond.correct, cond.total()) << " / "
         << pct(cond.false_positive, cond.total()) << " / "
         << pct(cond.false_negative, cond.total()) << " |";
    }
    md << " **" << pct(t.overall.correct, t.overall.total()) << "** |\n\n";
  }
  md << "| recogniser | overall correct | false positive | false negative | no object: answered "
        "none | CPU ms per pair |\n";
  md << "|---|---|---|---|---|---|\n";
  const double ms[3] = {r.recognise_ms_thesis, r.recognise_ms_fused, r.shape_context_ms};
  for (size_t a = 0; a < r.tables.size(); ++a) {
    const Outcome& o = r.tables[a].overall;
    const Outcome& neg = r.tables[a].negatives;
    std::snprintf(buf, sizeof(buf), "| %s | %s %% | %s %% | %s %% | %s %% (%d) | %.1f |\n",
                  r.tables[a].rule.c_str(), pct(o.correct, o.total()).c_str(),
                  pct(o.false_positive, o.total()).c_str(),
                  pct(o.false_negative, o.total()).c_str(), pct(neg.correct, neg.total()).c_str(),
                  neg.total(), ms[a]);
    md << buf;
  }
  md << "\nThesis (its own photographs, its rule): about 93.6 % overall; target for the fused "
        "rule: 97 %; shape context clearly below.\n\n";
  // Where the fused rule is lost (tools/eval/stereo_losses.h).
  int lost = 0;
  for (int n : r.fused_losses) lost += n;
  md << "Where the fused rule is lost: " << lost << " of " << r.test_pairs
     << " positive pairs, by the true class's candidate (of them, answered with another "
        "class)\n\n| why | pairs | another class answered |\n|---|---|---|\n";
  for (int k = 0; k < kFusedLosses; ++k) {
    md << "| " << FusedLossName(static_cast<FusedLoss>(k)) << " | " << r.fused_losses[k] << " | "
       << r.fused_losses_false_positive[k] << " |\n";
  }
  md << "\nObject-free pairs answered, by class:";
  const char* separator = " ";
  for (const auto& [name, n] : r.fused_object_free_answers) {
    md << separator << name << " " << n;
    separator = ", ";
  }
  md << (r.fused_object_free_answers.empty() ? " none.\n\n" : ".\n\n");
  if (r.fitted) {
    const FusedFit& f = r.fused_fit;
    const StereoRecogniser::Params d;
    md << "### Fused-rule weights fitted on validation rooms\n\n";
    md << f.pairs
       << " validation pairs (the test steps, and rooms without their object, in "
          "rooms that are neither training nor test rooms), grid search:\n\n";
    md << "| | weight scale | weight colour | weight shape | errorP scale | largest errorP | min "
          "score | validation correct |\n|---|---|---|---|---|---|---|---|\n";
    std::snprintf(buf, sizeof(buf),
                  "| defaults | %.1f | %.1f | %.1f | %.0f | %.0f | %.2f | %s %% |\n",
                  d.weight_scale, d.weight_colour, d.weight_shape, d.error_p_scale,
                  d.max_error_p_fused, d.min_score, pct(f.base_correct, f.pairs).c_str());
    md << buf;
    std::snprintf(buf, sizeof(buf),
                  "| fitted | %.1f | %.1f | %.1f | %.0f | %.0f | %.2f | %s %% |\n\n",
                  f.params.weight_scale, f.params.weight_colour, f.params.weight_shape,
                  f.params.error_p_scale, f.params.max_error_p_fused, f.params.min_score,
                  pct(f.correct, f.pairs).c_str());
    md << buf;
  }
  auto scale_table = [&](const std::vector<ScaleError>& per_object, const ScaleError& overall) {
    md << "| object | pairs | measured | mean distance | median error | 90th percentile | within "
          "3 % | measured: median / 90th pct | mean measured | mean truth | mesh extent |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|\n";
    std::vector<ScaleError> rows = per_object;
    rows.push_back(overall);
    for (const ScaleError& e : rows) {
      std::snprintf(buf, sizeof(buf),
                    "| %s | %d | %d | %.2f m | %.2f %% | %.2f %% | %.0f %% | %.2f / %.2f %% | %.3f "
                    "m | %.3f m | %.3f m |\n",
                    e.object.c_str(), e.pairs, e.measured, e.mean_distance_m, e.median_percent,
                    e.p90_percent, 100 * e.within_3_percent, e.measured_median_percent,
                    e.measured_p90_percent, e.mean_d_m, e.mean_truth_d_m, e.true_extent_m);
      md << buf;
    }
  };
  md << "### 3D scale within 2 m (12 cm baseline)\n\n";
  md << "Against the renderer's truth: the largest distance between two of the object's visible "
        "3D points. Every test pair within 2 m counts; one where the true class's colours found "
        "no object (or the thesis's chain no D) counts as an infinite error (inf).\n\n"
        "The thesis's D of the true class's measurement:\n\n";
  scale_table(r.scale_errors, r.scale_overall);
  md << "\nThe silhouette scale (ours, used by the fused rule):\n\n";
  scale_table(r.silhouette_scale_errors, r.silhouette_scale_overall);
  md << "\n### Training examples\n\nD and silhouette scale of each labelled training pair, "
        "against the mesh's extent (largest vertex distance).\n\n"
        "| object | examples | D per pair (m) | silhouette scale per pair (m) | mesh extent |\n"
        "|---|---|---|---|---|\n";
  for (const std::string& o : r.objects) {
    auto it = r.training_scales.find(o);
    std::string d, sil;
    if (it != r.training_scales.end()) {
      for (const auto& [dv, sv] : it->second) {
        std::snprintf(buf, sizeof(buf), "%s%.3f", d.empty() ? "" : " / ", dv);
        d += buf;
        std::snprintf(buf, sizeof(buf), "%s%.3f", sil.empty() ? "" : " / ", sv);
        sil += buf;
      }
    }
    std::snprintf(buf, sizeof(buf), "| %s | %d | %s | %s | %.3f m |\n", o.c_str(),
                  r.training_examples.count(o) ? r.training_examples.at(o) : 0, d.c_str(),
                  sil.c_str(), r.training_extent_m.count(o) ? r.training_extent_m.at(o) : 0.0);
    md << buf;
  }
  if (!r.training_failures.empty()) {
    md << "\nTraining pairs that gave no example:\n\n";
    for (const std::string& f : r.training_failures) md << "- " << f << "\n";
  }
  std::snprintf(buf, sizeof(buf),
                "\nRendering %.1f ms CPU per pair; wall time %.0f s with %d threads.\n",
                r.render_ms, r.wall_seconds, options.threads);
  md << buf;
  return md.str();
}

}  // namespace silhouette::eval
