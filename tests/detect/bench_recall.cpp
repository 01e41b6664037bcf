// bench_recall: the detector's recall and accuracy per class of real light
// and real lenses (recall_classes.h): found / total, wrong ids, false
// targets, vertex RMS and bias, per class and per id, and why the missed
// targets were rejected. A benchmark that reports figures; test_recall
// asserts what must hold.
//
//   bench_recall [--frames N] [--class NAME] [--seed S] [--dump DIR]
//
// --dump writes each view with a missed target as DIR/<class>_<frame>.png.
#include "recall_classes.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <opencv2/imgcodecs.hpp>

using namespace poscom;
using namespace poscom::test;

namespace {

struct ClassResult {
  RecallTally all;
  std::map<int, RecallTally> by_id;
  int false_targets = 0, frames = 0;
  std::array<long, kDetectorRejectionCount> rejections{};
  std::vector<double> ms;
};

ClassResult run_class(const RecallClass &c, int frames, uint64_t seed,
                      const char *dump_dir) {
  ClassResult r;
  std::mt19937_64 rng(seed);
  for (int f = 0; f < frames; ++f) {
    const RecallFrame rf = c.make(rng);
    const RenderedView v = render_view(rf.scene, 0);
    const Detector det(Catalog::thesis_default(), rf.options);
    DetectorStats st;
    const ViewDetections d = det.detect(v.image, &st);
    r.ms.push_back(st.total_ms);
    ++r.frames;
    bool missed = false;
    for (const TargetTruth &t : v.truth) {
      if (!t.in_view || !t.facing)
        continue;
      const TruthMatch m = match_truth(t, d);
      r.all.add(t, m);
      r.by_id[t.id].add(t, m);
      missed |= !m.found;
    }
    r.false_targets += unmatched_detections(v.truth, d);
    if (missed)
      for (int k = 0; k < kDetectorRejectionCount; ++k)
        r.rejections[k] += st.rejections[k];
    if (missed && dump_dir)
      cv::imwrite(std::string(dump_dir) + "/" + c.name + "_" +
                      std::to_string(f) + ".png",
                  v.image);
  }
  return r;
}

double median(std::vector<double> v) {
  if (v.empty())
    return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

void print(const RecallClass &c, const ClassResult &r) {
  const RecallTally &a = r.all;
  printf("%-13s %4d/%-4d found %6.2f %%  wrong %d  false %d  vertex RMS "
         "%.4f px  bias %+.4f px  median %.1f ms   (%s)\n",
         c.name.c_str(), a.found, a.total, 100 * a.recall(), a.wrong,
         r.false_targets, a.rms(), a.bias(), median(r.ms),
         c.description.c_str());
  printf("%13s", "");
  for (const auto &[id, t] : r.by_id)
    printf(" id %d %d/%d %.3f", id, t.found, t.total, t.rms());
  printf("\n");
  if (a.found < a.total) {
    printf("%13s rejections in frames with a miss:", "");
    for (int k = 0; k < kDetectorRejectionCount; ++k)
      if (r.rejections[k])
        printf(" %s %ld", to_string(DetectorRejection(k)), r.rejections[k]);
    printf("\n");
  }
}

} // namespace

int main(int argc, char **argv) {
  int frames = 30;
  uint64_t seed = 14;
  const char *only = nullptr, *dump = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc)
      frames = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--class") && i + 1 < argc)
      only = argv[++i];
    else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc)
      seed = std::strtoull(argv[++i], nullptr, 10);
    else if (!std::strcmp(argv[i], "--dump") && i + 1 < argc)
      dump = argv[++i];
    else {
      fprintf(stderr,
              "usage: bench_recall [--frames N] [--class NAME] [--seed S] "
              "[--dump DIR]\n");
      return 2;
    }
  }
  for (const RecallClass &c : recall_classes()) {
    if (only && c.name != only)
      continue;
    print(c, run_class(c, frames, seed, dump));
    fflush(stdout);
  }
  return 0;
}
