// Benchmark (not a test): time to render the default cell, per view, under
// clean and full conditions. Prints figures; run by hand.
#include "poscom/render/scene.h"

#include <algorithm>
#include <cstdio>
#include <vector>

using namespace poscom;

namespace {

void bench(const char *name, const Scene &s, int repeats) {
  for (int view = 0; view < 2; ++view) {
    std::vector<double> t, cpu;
    RenderStats last;
    for (int r = 0; r < repeats; ++r) {
      const RenderedView v = render_view(s, view);
      t.push_back(v.stats.seconds);
      cpu.push_back(v.stats.cpu_seconds);
      last = v.stats;
    }
    std::sort(t.begin(), t.end());
    std::sort(cpu.begin(), cpu.end());
    std::printf(
        "%-20s view %d: cpu median %.3f s (min %.3f, max %.3f); wall median "
        "%.3f s; targets %d, visited %ld, clipped %ld px\n",
        name, view, cpu[cpu.size() / 2], cpu.front(), cpu.back(),
        t[t.size() / 2], last.targets_drawn, last.pixels_visited,
        last.pixels_clipped);
  }
}

} // namespace

int main(int argc, char **argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 7;
  Scene s = make_default_cell();
  bench("clean 8-bit", s, repeats);
  s.conditions.blur_sigma_px = 0.7;
  s.conditions.read_noise_dn = 2;
  s.conditions.electrons_per_dn = 4;
  s.conditions.gamma = 0.8;
  s.conditions.clutter_count = 30;
  bench("blur+noise+clutter", s, repeats);
  s.conditions.bit_depth = 16;
  bench("same, 16-bit", s, repeats);
  return 0;
}
