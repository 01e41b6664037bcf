#include "poscom/detect/coarse_search.h"

#include "poscom/detect/simd.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace poscom {
namespace {

struct ScanLimits {
  float min_gradient, min_contrast, ratio_lo, ratio_hi;
  /// Bright-side limit of the flag pass, and of a seed: the flag pass lets
  /// saturated sides through when saturated seeds are collected.
  float flag_saturation, saturation;
  float flat_fraction, flat_floor;
  const NoiseProfile *noise = nullptr;
  int half_window, probe;
  /// The gradient-maximum test runs in flag_gradient_maxima: its window
  /// stays inside [1, n - 2] (half_window <= probe + 1, as by default).
  bool max_in_flags;
};

// First and last position of a scan line of n values that can be a seed:
// the probes and the flatness windows stay inside the line.
int scan_first(const ScanLimits &lim) {
  return std::max(lim.probe + 2, lim.half_window);
}
int scan_last(const ScanLimits &lim, int n) { return n - lim.probe - 3; }

// Range of v over [i, i + n): a side that is a card face is flat there.
float side_range(const float *v, int i, int n) {
  float lo = v[i], hi = v[i];
  for (int k = 1; k < n; ++k) {
    lo = std::min(lo, v[i + k]);
    hi = std::max(hi, v[i + k]);
  }
  return hi - lo;
}

// Gradient maximum in the N x 1 window around i: earlier positions strictly
// smaller, later ones not larger (one seed per plateau).
bool is_gradient_max(const float *grad, int n, int i, int half_window) {
  for (int j = i - half_window; j <= i + half_window; ++j)
    if (j != i && j > 0 && j + 1 < n &&
        !(j < i ? grad[j] < grad[i] : grad[j] <= grad[i]))
      return false;
  return true;
}

// The same test for a whole scan line, where it vectorises (coarse search
// 0.56x on photographs). The default window (N = 5) has its own loop: one
// pass instead of two.
POSCOM_SIMD_CLONES
void flag_gradient_maxima(const float *grad, int n, const ScanLimits &lim,
                          uint8_t *cand) {
  const int lo = scan_first(lim), hi = scan_last(lim, n);
  if (lim.half_window == 2) {
    for (int i = lo; i <= hi; ++i)
      cand[i] &= (grad[i - 1] < grad[i]) & (grad[i - 2] < grad[i]) &
                 (grad[i + 1] <= grad[i]) & (grad[i + 2] <= grad[i]);
    return;
  }
  for (int k = 1; k <= lim.half_window; ++k)
    for (int i = lo; i <= hi; ++i)
      cand[i] &= (grad[i - k] < grad[i]) & (grad[i + k] <= grad[i]);
}

// First pass over a scan line, branch-free so that it vectorises: flags the
// positions whose gradient, side contrast and side ratio could be a
// target's. On a plain or noisy background the ratio test alone rejects
// almost every pixel, so the gradient-maximum and flatness tests of the
// second pass run on a few positions only. Built for AVX2 as well (chosen at
// load time): the same flags, twice as many per instruction.
POSCOM_SIMD_CLONES
void flag_candidates(const float *v, int n, const ScanLimits &lim, float *grad,
                     uint8_t *cand) {
  for (int i = 1; i + 1 < n; ++i)
    grad[i] = std::abs(v[i + 1] - v[i - 1]);
  grad[0] = grad[n - 1] = 0;
  const int p = lim.probe;
  for (int i = p + 1; i + p + 1 < n; ++i) {
    const float s1 = 0.5f * (v[i - p] + v[i - p - 1]);
    const float s2 = 0.5f * (v[i + p] + v[i + p + 1]);
    const float dark = std::min(s1, s2), bright = std::max(s1, s2);
    cand[i] = (grad[i] >= lim.min_gradient) &
              (bright - dark >= lim.min_contrast) &
              (bright < lim.flag_saturation) & (dark >= lim.ratio_lo * bright) &
              (dark <= lim.ratio_hi * bright);
  }
  if (lim.max_in_flags)
    flag_gradient_maxima(grad, n, lim, cand);
}

// One scan line of n linear values; grad and cand are scratch of size n.
void scan_line(const float *v, int n, float *grad, uint8_t *cand,
               const ScanLimits &lim, int axis, int b,
               std::vector<EdgeSeed> &seeds, std::vector<EdgeSeed> *saturated) {
  if (n < 2 * lim.probe + 6)
    return;
  flag_candidates(v, n, lim, grad, cand);
  const int lo = scan_first(lim), hi = scan_last(lim, n);
  for (int i = lo; i <= hi; ++i) {
    if (!cand[i]) {
      // Candidates are rare: skip eight flags at a time.
      uint64_t word;
      while (i + 8 <= hi && (std::memcpy(&word, cand + i, 8), word == 0))
        i += 8;
      if (!cand[i])
        continue;
    }
    if (!lim.max_in_flags && !is_gradient_max(grad, n, i, lim.half_window))
      continue;
    const float s1 = 0.5f * (v[i - lim.probe] + v[i - lim.probe - 1]);
    const float s2 = 0.5f * (v[i + lim.probe] + v[i + lim.probe + 1]);
    const float dark = std::min(s1, s2), bright = std::max(s1, s2);
    // Photo texture has gradient maxima everywhere; a target edge has flat
    // card faces on both sides. Cheap, and it removes most seeds on photos.
    // The dark side is flat over 3 px around its probe; the bright side (the
    // card's margin or the gap, both as wide as a stripe, >= 8 px) one pixel
    // farther out too: 5100 seeds on the photographs, 27 % fewer than the
    // 7019 of the 3 px test alone, with the same recognition.
    // On a noisy frame the step must stand out of the noise, and a flat
    // face's range grows with it.
    if (lim.noise && bright - dark < kStepNoiseSigmas * lim.noise->at(bright))
      continue;
    const float flat =
        std::max(lim.flat_floor, lim.flat_fraction * (bright - dark));
    const bool left_dark = s1 < s2;
    const float flat_left =
        lim.noise ? std::max(flat, kFlatNoiseSigmas * lim.noise->at(s1)) : flat;
    const float flat_right =
        lim.noise ? std::max(flat, kFlatNoiseSigmas * lim.noise->at(s2)) : flat;
    const int p = lim.probe;
    if (side_range(v, left_dark ? i - p - 1 : i - p - 2, left_dark ? 3 : 4) >
            flat_left ||
        side_range(v, i + p - 1, left_dark ? 4 : 3) > flat_right)
      continue;
    EdgeSeed s;
    s.x = axis == 0 ? i : b;
    s.y = axis == 0 ? b : i;
    s.scan_axis = axis;
    s.ratio = dark / bright;
    if (bright < lim.saturation)
      seeds.push_back(s);
    else if (saturated && dark < lim.saturation)
      saturated->push_back(s);
    i += lim.half_window; // the next maximum is at least a window away
  }
}

// Linear values of scan row y (x = 0 .. width-1).
// PS: bytes per pixel, a constant so that the contiguous GRAY8 / GRAY16
// rows keep their plain indexed loads (packed 4:2:2 luma has PS 2).
template <typename T, size_t PS = sizeof(T)>
void load_row(const LinearImage &img, int y, std::vector<float> &v) {
  const uchar *row = img.data + size_t(y) * img.step;
  constexpr size_t ps = PS;
  for (int x = 0; x < img.width; ++x)
    v[x] = img.lut[*reinterpret_cast<const T *>(row + x * ps)];
}

// Linear values of the scan columns x0, x0 + k, ... (ncols of them) as
// contiguous lines (cols[j * stride + y]), gathered row by row: walking a
// column down the frame touches a new cache line per pixel. The stride is
// padded off a multiple of 4 kB so the lines do not alias in the L1 cache.
template <typename T, size_t PS = sizeof(T)>
void load_columns(const LinearImage &img, int x0, int k, int ncols,
                  size_t stride, float *cols) {
  for (int y = 0; y < img.height; ++y) {
    const uchar *row = img.data + size_t(y) * img.step;
    constexpr size_t ps = PS;
    float *dst = cols + y;
    for (int j = 0, x = x0; j < ncols; ++j, x += k)
      dst[size_t(j) * stride] =
          img.lut[*reinterpret_cast<const T *>(row + x * ps)];
  }
}

// Columns are gathered this many at a time: the block stays in L2 and no
// frame-sized scratch is allocated per frame (page faults cost more than
// the scan on a virtual machine).
constexpr int kColumnBlock = 16;

// What one part of the scan found: the seeds of its lines in scan order.
struct ScanPart {
  std::vector<EdgeSeed> seeds, saturated;
  int lines = 0;
};

// Scan rows y = first, first + k, ... below y_end.
template <typename T, size_t PS = sizeof(T)>
void scan_rows(const LinearImage &img, const ScanLimits &lim, int k, int first,
               int y_end, bool want_saturated, ScanPart &out) {
  std::vector<float> v(img.width), grad(img.width);
  std::vector<uint8_t> cand(img.width);
  for (int y = first; y < y_end; y += k) {
    load_row<T, PS>(img, y, v);
    scan_line(v.data(), img.width, grad.data(), cand.data(), lim, 0, y,
              out.seeds, want_saturated ? &out.saturated : nullptr);
    ++out.lines;
  }
}

// Scan columns x = first, first + k, ... below x_end, kColumnBlock at a
// time.
template <typename T, size_t PS = sizeof(T)>
void scan_columns(const LinearImage &img, const ScanLimits &lim, int k,
                  int first, int x_end, bool want_saturated, ScanPart &out) {
  const size_t stride = size_t(img.height) + 16;
  std::vector<float> cols(kColumnBlock * stride), grad(img.height);
  std::vector<uint8_t> cand(img.height);
  for (int x0 = first; x0 < x_end; x0 += kColumnBlock * k) {
    const int ncols = std::min(kColumnBlock, (x_end - x0 + k - 1) / k);
    load_columns<T, PS>(img, x0, k, ncols, stride, cols.data());
    for (int j = 0; j < ncols; ++j) {
      scan_line(cols.data() + j * stride, img.height, grad.data(), cand.data(),
                lim, 1, x0 + j * k, out.seeds,
                want_saturated ? &out.saturated : nullptr);
      ++out.lines;
    }
  }
}

// Rows, then columns, each split into bands of whole scan lines (two per
// thread, so that a band of busy texture does not hold the others up); the
// bands' seeds are joined in scan order, the same seeds in the same order
// as one pass.
template <typename T, size_t PS = sizeof(T)>
void scan_all(const LinearImage &img, const ScanLimits &lim, int k,
              const WorkerPool *pool, std::vector<EdgeSeed> &seeds,
              DetectorStats &stats, std::vector<EdgeSeed> *saturated) {
  const int bands = pool ? 2 * pool->threads() : 1;
  const int rows = (img.height - k / 2 + k - 1) / k;
  const int col_blocks =
      ((img.width - k / 2 + k - 1) / k + kColumnBlock - 1) / kColumnBlock;
  const int row_bands = std::max(1, std::min(bands, rows));
  const int col_bands = std::max(1, std::min(bands, col_blocks));
  std::vector<ScanPart> parts(row_bands + col_bands);
  auto run = [&](int p) {
    if (p < row_bands) {
      const int l0 = rows * p / row_bands, l1 = rows * (p + 1) / row_bands;
      scan_rows<T, PS>(img, lim, k, k / 2 + l0 * k,
                       std::min(img.height, k / 2 + l1 * k), saturated,
                       parts[p]);
    } else {
      const int q = p - row_bands;
      const int b0 = col_blocks * q / col_bands,
                b1 = col_blocks * (q + 1) / col_bands;
      scan_columns<T, PS>(img, lim, k, k / 2 + b0 * kColumnBlock * k,
                          std::min(img.width, k / 2 + b1 * kColumnBlock * k),
                          saturated, parts[p]);
    }
  };
  if (pool)
    pool->run(static_cast<int>(parts.size()), run);
  else
    for (int p = 0; p < static_cast<int>(parts.size()); ++p)
      run(p);
  for (ScanPart &p : parts) {
    seeds.insert(seeds.end(), p.seeds.begin(), p.seeds.end());
    if (saturated)
      saturated->insert(saturated->end(), p.saturated.begin(),
                        p.saturated.end());
    stats.scan_lines += p.lines;
  }
}

} // namespace

std::vector<EdgeSeed> coarse_search(const LinearImage &img,
                                    const DetectorOptions &o, double ratio_lo,
                                    double ratio_hi, DetectorStats &stats,
                                    std::vector<EdgeSeed> *saturated,
                                    const NoiseProfile *noise,
                                    const WorkerPool *pool) {
  ScanLimits lim;
  lim.noise = noise;
  lim.min_gradient = static_cast<float>(o.min_gradient);
  lim.min_contrast = static_cast<float>(o.min_contrast);
  lim.ratio_lo =
      static_cast<float>(std::max(0.0, ratio_lo - o.seed_ratio_slack));
  lim.ratio_hi = static_cast<float>(ratio_hi + o.seed_ratio_slack);
  lim.saturation = static_cast<float>(o.saturation_level);
  lim.flag_saturation = saturated ? 2.0f : lim.saturation;
  lim.flat_fraction = static_cast<float>(o.seed_flat_fraction);
  lim.flat_floor = static_cast<float>(o.seed_flat_floor);
  lim.half_window = std::max(1, o.gradient_window_px / 2);
  lim.probe = std::max(2, o.probe_offset_px);
  lim.max_in_flags = lim.half_window <= lim.probe + 1;
  const int k = std::max(1, o.scan_spacing_px);
  std::vector<EdgeSeed> seeds;
  if (img.is16)
    scan_all<uint16_t>(img, lim, k, pool, seeds, stats, saturated);
  else if (img.pixel_step == 2) // packed 4:2:2 luma
    scan_all<uint8_t, 2>(img, lim, k, pool, seeds, stats, saturated);
  else
    scan_all<uint8_t>(img, lim, k, pool, seeds, stats, saturated);
  stats.seeds += static_cast<int>(seeds.size());
  return seeds;
}

} // namespace poscom
