#include "sim/world/procedural_textures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/text.h"

namespace doe::sim {
namespace {

constexpr float kPi = 3.14159265358979f;
using Rgb = Eigen::Vector3f;

std::string Str(const Rgb& c) {
  return "(" + FormatNumber(c.x()) + ", " + FormatNumber(c.y()) + ", " + FormatNumber(c.z()) + ")";
}

void CheckColour(const char* field, const Rgb& c) {
  if (!(c.minCoeff() >= 0.0f && c.maxCoeff() <= 1.0f))
    throw InputError(std::string(field) + " = " + Str(c) + ": each channel must be in [0, 1]");
}

void CheckSize(cv::Size size, int min, const char* what) {
  if (size.width < min || size.height < min)
    throw InputError(std::string(what) + " texture size " + std::to_string(size.width) + "x" +
                     std::to_string(size.height) + ": must be at least " + std::to_string(min) + "x" +
                     std::to_string(min));
}

float Smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

float Frac(float x) { return x - std::floor(x); }

// Uniform in [0, 1) from a hash.
float Unit(uint64_t h) { return static_cast<float>(h >> 40) * (1.0f / 16777216.0f); }

uint8_t ToByte(float v) { return static_cast<uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); }

cv::Vec3b ToBgr(const Rgb& c) { return cv::Vec3b(ToByte(c.z()), ToByte(c.y()), ToByte(c.x())); }

cv::Scalar Bgr(const Rgb& c) { return cv::Scalar(ToByte(c.z()), ToByte(c.y()), ToByte(c.x())); }

Rgb Clamp01(const Rgb& c) { return c.cwiseMax(0.0f).cwiseMin(1.0f); }

// The colour scaled by a random brightness in [1 - amount, 1 + amount].
Rgb Jitter(const Rgb& c, Rng& rng, double amount) {
  return Clamp01(c * static_cast<float>(rng.Uniform(1.0 - amount, 1.0 + amount)));
}

// An image whose pixel (x, y) is shade(x, y) (rgb). Rows run in parallel: shaders are pure functions
// of the pixel, so the bytes do not depend on the scheduling.
template <typename Shader>
cv::Mat ShadePixels(cv::Size size, const Shader& shade) {
  cv::Mat image(size, CV_8UC3);
  cv::parallel_for_(cv::Range(0, size.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      cv::Vec3b* row = image.ptr<cv::Vec3b>(y);
      for (int x = 0; x < size.width; ++x) row[x] = ToBgr(shade(x, y));
    }
  });
  return image;
}

int64_t Wrap(int64_t i, int period) {
  if (period <= 0) return i;
  const int64_t m = i % period;
  return m < 0 ? m + period : m;
}

float Quintic(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

// Distance between a and b on a circle of circumference `period`.
float WrappedDistance(float a, float b, float period) {
  const float d = std::abs(a - b);
  return std::min(d, period - d);
}

// ---- Text-like marks ----------------------------------------------------------------------------

// A pronounceable random word of about `letters` letters.
std::string Word(Rng& rng, int letters, bool upper) {
  static const char* kConsonants = "bcdfghklmnprstvwz";
  static const char* kVowels = "aeioua";
  std::string w;
  bool vowel = rng.Chance(0.3);
  while (static_cast<int>(w.size()) < letters) {
    const char c = vowel ? kVowels[rng.Int(0, 5)] : kConsonants[rng.Int(0, 16)];
    w.push_back(upper ? static_cast<char>(c - 'a' + 'A') : c);
    vowel = rng.Chance(vowel ? 0.8 : 0.65) ? !vowel : vowel;
  }
  return w;
}

// Random words (or digits) until the text would be wider than max_width pixels.
std::string Line(Rng& rng, int max_width, int font, double scale, int thickness, bool upper = false,
                 bool numbers = false) {
  std::string line;
  int baseline = 0;
  for (int guard = 0; guard < 64; ++guard) {
    std::string word = numbers ? std::to_string(rng.Int(0, 99999)) : Word(rng, rng.Int(2, 9), upper);
    if (!numbers && guard == 0 && !upper) word[0] = static_cast<char>(word[0] - 'a' + 'A');
    const std::string candidate = line.empty() ? word : line + " " + word;
    if (cv::getTextSize(candidate, font, scale, thickness, &baseline).width > max_width) break;
    line = candidate;
  }
  return line;
}

// Font scale that makes capital letters about `height` pixels tall.
double ScaleFor(int font, double height) {
  int baseline = 0;
  const int h = cv::getTextSize("H", font, 1.0, 1, &baseline).height;
  return height / std::max(1, h);
}

// Lines of text filling a rectangle (paragraphs with short last lines).
void TextBlock(cv::Mat& image, const cv::Rect& area, Rng& rng, const Rgb& colour, double glyph_px,
               int font = cv::FONT_HERSHEY_SIMPLEX, double spacing = 1.9) {
  const double scale = ScaleFor(font, glyph_px);
  const int thickness = glyph_px > 14 ? 2 : 1;
  const int step = std::max(3, static_cast<int>(glyph_px * spacing));
  int lines_left = rng.Int(2, 6);
  for (int y = area.y + static_cast<int>(glyph_px); y <= area.y + area.height; y += step) {
    const bool last = --lines_left == 0;
    const int width = last ? static_cast<int>(area.width * rng.Uniform(0.2, 0.7)) : area.width;
    cv::putText(image, Line(rng, width, font, scale, thickness), {area.x, y}, font, scale, Bgr(colour),
                thickness, cv::LINE_AA);
    if (last) {
      y += step / 2;
      lines_left = rng.Int(2, 6);
    }
  }
}

void FitText(cv::Mat& image, const std::string& text, const cv::Rect& box, const Rgb& colour, int font,
             int thickness) {
  int baseline = 0;
  const cv::Size s = cv::getTextSize(text, font, 1.0, thickness, &baseline);
  const double scale =
      std::min(box.width / std::max(1.0, 1.0 * s.width), box.height / std::max(1.0, 1.0 * s.height));
  const cv::Size t = cv::getTextSize(text, font, scale, thickness, &baseline);
  cv::putText(image, text, {box.x + (box.width - t.width) / 2, box.y + (box.height + t.height) / 2}, font,
              scale, Bgr(colour), thickness, cv::LINE_AA);
}

const std::array<Rgb, 12> kInks = {
    Rgb(0.80f, 0.15f, 0.12f), Rgb(0.10f, 0.35f, 0.70f), Rgb(0.95f, 0.70f, 0.10f), Rgb(0.15f, 0.55f, 0.30f),
    Rgb(0.55f, 0.20f, 0.60f), Rgb(0.95f, 0.45f, 0.15f), Rgb(0.10f, 0.60f, 0.65f), Rgb(0.20f, 0.20f, 0.25f),
    Rgb(0.85f, 0.30f, 0.50f), Rgb(0.40f, 0.70f, 0.20f), Rgb(0.25f, 0.25f, 0.55f), Rgb(0.60f, 0.45f, 0.25f)};

Rgb Ink(Rng& rng) { return kInks[static_cast<size_t>(rng.Int(0, static_cast<int>(kInks.size()) - 1))]; }

}  // namespace

// ---- Building blocks ----------------------------------------------------------------------------

uint64_t HashCell(int64_t x, int64_t y, uint64_t seed) {
  return Hash64(seed ^ Hash64(static_cast<uint64_t>(x) ^ Hash64(static_cast<uint64_t>(y) + 0x51ed27ULL)));
}

namespace {

// The hashes of a noise cell's four corners, (ix, iy), (ix + 1, iy), (ix, iy + 1), (ix + 1, iy + 1),
// memoised per thread: neighbouring texels fall into the same cell of every octave, and hashing the
// corners was most of the noise's cost (half of building an office). A direct-mapped table, so the
// cells of a texel's octaves (different seeds) rarely evict each other; the values are the hashes
// themselves, so results do not change.
struct CornerHashes {
  int64_t ix = 0, iy = 0;
  uint64_t seed = 0;
  int period_x = 0, period_y = 0;
  bool filled = false;
  uint64_t hash[4] = {0, 0, 0, 0};
};

const uint64_t* CellCorners(int64_t ix, int64_t iy, uint64_t seed, int period_x, int period_y) {
  thread_local std::array<CornerHashes, 64> table;
  const uint64_t key = seed ^ (static_cast<uint64_t>(ix) * 0x9E3779B97F4A7C15ULL) ^
                       (static_cast<uint64_t>(iy) * 0xC2B2AE3D27D4EB4FULL);
  CornerHashes& e = table[(key ^ (key >> 29)) & 63];
  if (!e.filled || e.ix != ix || e.iy != iy || e.seed != seed || e.period_x != period_x || e.period_y != period_y) {
    e.ix = ix, e.iy = iy, e.seed = seed, e.period_x = period_x, e.period_y = period_y, e.filled = true;
    const int64_t x0 = Wrap(ix, period_x), x1 = Wrap(ix + 1, period_x);
    const int64_t y0 = Wrap(iy, period_y), y1 = Wrap(iy + 1, period_y);
    e.hash[0] = HashCell(x0, y0, seed), e.hash[1] = HashCell(x1, y0, seed);
    e.hash[2] = HashCell(x0, y1, seed), e.hash[3] = HashCell(x1, y1, seed);
  }
  return e.hash;
}

}  // namespace

float ValueNoise(float x, float y, uint64_t seed, int period_x, int period_y) {
  const float fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const float tx = Quintic(x - fx), ty = Quintic(y - fy);
  const uint64_t* h = CellCorners(ix, iy, seed, period_x, period_y);
  const float a = Unit(h[0]), b = Unit(h[1]), c = Unit(h[2]), d = Unit(h[3]);
  const float top = a + tx * (b - a), bottom = c + tx * (d - c);
  return top + ty * (bottom - top);
}

float GradientNoise(float x, float y, uint64_t seed, int period_x, int period_y) {
  static constexpr float kD = 0.70710678f;
  static constexpr float kDirections[8][2] = {{1, 0},   {-1, 0},   {0, 1},    {0, -1},
                                              {kD, kD}, {-kD, kD}, {kD, -kD}, {-kD, -kD}};
  const float fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const float rx = x - fx, ry = y - fy;
  const uint64_t* h = CellCorners(ix, iy, seed, period_x, period_y);
  auto dot = [&](uint64_t hash, float dx, float dy) {
    const float* g = kDirections[hash & 7u];
    return g[0] * dx + g[1] * dy;
  };
  const float a = dot(h[0], rx, ry), b = dot(h[1], rx - 1, ry);
  const float c = dot(h[2], rx, ry - 1), d = dot(h[3], rx - 1, ry - 1);
  const float tx = Quintic(rx), ty = Quintic(ry);
  const float top = a + tx * (b - a), bottom = c + tx * (d - c);
  return 1.41f * (top + ty * (bottom - top));
}

float Fbm(float x, float y, uint64_t seed, int octaves, float gain, int period_x, int period_y) {
  float sum = 0.0f, norm = 0.0f, amplitude = 1.0f, frequency = 1.0f;
  for (int o = 0; o < octaves; ++o) {
    sum += amplitude * GradientNoise(x * frequency, y * frequency, Hash64(seed + static_cast<uint64_t>(o)),
                                     period_x << o, period_y << o);
    norm += amplitude;
    amplitude *= gain;
    frequency *= 2.0f;
  }
  return norm > 0.0f ? sum / norm * 1.6f : 0.0f;  // sums of octaves rarely reach the bound
}

// ---- Materials ----------------------------------------------------------------------------------

void NoiseOptions::Check() const {
  CheckColour("rgb_a", rgb_a);
  CheckColour("rgb_b", rgb_b);
  if (cells < 1) throw InputError("cells = " + std::to_string(cells) + ": must be >= 1");
  if (octaves < 1 || octaves > 10)
    throw InputError("octaves = " + std::to_string(octaves) + ": must be in 1..10");
}

cv::Mat NoiseTexture(cv::Size size, uint64_t seed, const NoiseOptions& o) {
  o.Check();
  CheckSize(size, 1, "noise");
  const float sx = static_cast<float>(o.cells) / size.width, sy = static_cast<float>(o.cells) / size.height;
  return ShadePixels(size, [&](int x, int y) {
    const float n = Fbm(x * sx, y * sy, seed, o.octaves, 0.5f, o.cells, o.cells);
    return Rgb(o.rgb_a + (o.rgb_b - o.rgb_a) * Smoothstep(-0.8f, 0.8f, n));
  });
}

void WoodOptions::Check() const {
  CheckColour("rgb", rgb);
  if (planks < 1 || planks > 256)
    throw InputError("planks = " + std::to_string(planks) + ": must be in 1..256");
  if (!(rings > 0.0f) || rings > 1000.0f)
    throw InputError("rings = " + FormatNumber(rings) + ": must be in (0, 1000]");
  if (!(knots >= 0.0f) || knots > 20.0f)
    throw InputError("knots = " + FormatNumber(knots) + ": must be in [0, 20]");
  if (!(contrast >= 0.0f) || contrast > 3.0f)
    throw InputError("contrast = " + FormatNumber(contrast) + ": must be in [0, 3]");
}

cv::Mat WoodTexture(cv::Size size, uint64_t seed, const WoodOptions& o) {
  o.Check();
  CheckSize(size, 1, "wood");
  const int w = size.width, h = size.height;
  const float board_px = static_cast<float>(h) / o.planks;
  struct Knot {
    float x, y, rx, ry;  // pixels
  };
  struct Board {
    float tint, ring_offset, curve_phase, joint;  // joint: first end joint (fraction of the width)
    Rgb hue;
    std::vector<Knot> knots;
  };
  Rng rng(seed);
  std::vector<Board> boards(static_cast<size_t>(o.planks));
  const float knot_scale = std::clamp(board_px / 60.0f, 0.5f, 3.0f) * std::max(1.0f, w / 1024.0f);
  for (int b = 0; b < o.planks; ++b) {
    Board& board = boards[static_cast<size_t>(b)];
    board.tint = static_cast<float>(rng.Uniform(0.86, 1.12));
    board.hue =
        Rgb(1.0f, static_cast<float>(rng.Uniform(0.95, 1.04)), static_cast<float>(rng.Uniform(0.9, 1.08)));
    board.ring_offset = static_cast<float>(rng.Uniform());
    board.curve_phase = static_cast<float>(rng.Uniform());
    board.joint = static_cast<float>(rng.Uniform());
    const int pieces = o.planks > 1 ? 2 : 1;
    for (int p = 0; p < pieces; ++p) {
      const int count = static_cast<int>(o.knots + rng.Uniform());
      for (int k = 0; k < count; ++k) {
        Knot knot;
        knot.x = static_cast<float>((board.joint + (p + rng.Uniform(0.1, 0.9)) / pieces) * w);
        knot.y = static_cast<float>((b + rng.Uniform(0.25, 0.75)) * board_px);
        knot.rx = static_cast<float>(rng.Uniform(5, 12)) * knot_scale;
        knot.ry = knot.rx * static_cast<float>(rng.Uniform(0.45, 0.8));
        board.knots.push_back(knot);
      }
    }
  }
  const uint64_t grain_seed = Hash64(seed ^ 0x9a41ULL), warp_seed = Hash64(seed ^ 0x77ULL);
  const uint64_t pore_seed = Hash64(seed ^ 0x313ULL);
  const int pore_cells = std::max(1, w / 9);
  const float pore_len = static_cast<float>(w) / pore_cells;
  const float c = o.contrast;
  return ShadePixels(size, [&](int px, int py) {
    const float x = (px + 0.5f) / w;
    const int b = std::min(o.planks - 1, static_cast<int>((py + 0.5f) / board_px));
    const Board& board = boards[static_cast<size_t>(b)];
    const float yl = ((py + 0.5f) - b * board_px) / board_px;  // 0..1 across the board
    const float along = Frac(x - board.joint);                 // 0..1 from the first joint
    const int piece = o.planks > 1 && along >= 0.5f ? 1 : 0;
    const uint64_t piece_seed = Hash64(seed + static_cast<uint64_t>(b * 2 + piece) * 7919ULL);
    // Ring coordinate: across the board, bent by low-frequency noise and a cathedral-like arch.
    const float arch = std::sin(2.0f * kPi * (x + board.curve_phase + 0.5f * piece));
    float t = yl + 0.04f * Fbm(x * 2.0f, yl * 1.5f, warp_seed + piece_seed, 3, 0.5f, 2, 0) +
              0.3f * arch * arch * (yl - 0.5f) * (yl - 0.5f);
    float knot_dark = 0.0f;
    for (const Knot& k : board.knots) {
      const float dx =
          WrappedDistance(px + 0.5f, k.x - std::floor(k.x / w) * w, static_cast<float>(w)) / k.rx;
      const float dy = (py + 0.5f - k.y) / k.ry;
      const float e2 = dx * dx + dy * dy;
      if (e2 > 30.0f) continue;
      const float e = std::sqrt(e2);
      t += 0.12f * std::exp(-0.25f * e2) * (dy >= 0 ? 1.0f : -1.0f);
      if (e < 1.0f)
        knot_dark = std::max(knot_dark, 0.35f + 0.3f * (1.0f - e) + 0.12f * (Frac(e * 3.0f) < 0.4f));
      else if (e < 1.25f)
        knot_dark = std::max(knot_dark, 0.45f * (1.25f - e) / 0.25f);
    }
    const float ring = Frac(t * o.rings + board.ring_offset);
    const float late = Smoothstep(0.6f, 0.9f, ring) * (1.0f - Smoothstep(0.94f, 1.0f, ring));
    const float streak = Smoothstep(0.62f, 0.95f, ValueNoise(x * 7.0f, (py + 0.5f) / 2.5f, grain_seed, 7, 0));
    // Pores: short dark dashes along the grain on a jittered row grid.
    const int row = py / 2;
    const float shift = Unit(HashCell(row, 0, pore_seed)) * pore_len;
    const float pos = (px + shift) / pore_len;
    const int cell = static_cast<int>(Wrap(static_cast<int64_t>(std::floor(pos)), pore_cells));
    const uint64_t ph = HashCell(cell, row, pore_seed);
    const float pore = Unit(ph) < 0.10f ? std::sin(kPi * Frac(pos)) : 0.0f;
    float shade = 1.06f - 0.22f * c * late - 0.14f * c * streak - 0.28f * c * pore;
    shade *= 1.0f + 0.05f * Fbm(x * 4.0f, (py + 0.5f) / h * 4.0f, piece_seed, 3, 0.5f, 4, 4);
    shade *= 1.0f - knot_dark;
    if (o.planks > 1) {
      const float edge = std::min(yl, 1.0f - yl) * board_px;  // pixels to the board's long edge
      if (edge < 1.2f)
        shade *= 0.45f;
      else if (edge < 3.0f)
        shade *= 0.88f;
      const float joint_px = std::min(std::min(along, 1.0f - along), std::abs(along - 0.5f)) * w;
      if (joint_px < 1.0f)
        shade *= 0.45f;
      else if (joint_px < 2.5f)
        shade *= 0.9f;
    }
    return Rgb(o.rgb.cwiseProduct(board.hue) * (board.tint * shade));
  });
}

void FabricOptions::Check() const {
  CheckColour("rgb", rgb);
  CheckColour("rgb2", rgb2);
  if (thread_px < 2 || thread_px > 32)
    throw InputError("thread_px = " + std::to_string(thread_px) + ": must be in 2..32");
  if (check_threads < 0 || check_threads > 1000)
    throw InputError("check_threads = " + std::to_string(check_threads) + ": must be in 0..1000");
}

cv::Mat FabricTexture(cv::Size size, uint64_t seed, const FabricOptions& o) {
  o.Check();
  CheckSize(size, 1, "fabric");
  const int tp = o.thread_px;
  const int threads_x = std::max(1, size.width / tp), threads_y = std::max(1, size.height / tp);
  const uint64_t slub_seed = Hash64(seed ^ 0x5105ULL), fuzz_seed = Hash64(seed ^ 0xf022ULL);
  const uint64_t pill_seed = Hash64(seed ^ 0x9111ULL);
  // Slubs (thicker stretches of a thread) about five threads long, periodic over the image.
  const int slubs_x = std::max(1, size.width / (5 * tp)), slubs_y = std::max(1, size.height / (5 * tp));
  auto thread_colour = [&](int index, bool warp) {
    const bool second = o.check_threads > 0 ? (index / o.check_threads) % 2 == 1 : !warp;
    const Rgb base = second ? o.rgb2 : o.rgb;
    return Rgb(base * (0.92f + 0.16f * Unit(HashCell(index, warp ? 1 : 2, seed))));
  };
  return ShadePixels(size, [&](int px, int py) {
    const int cx = static_cast<int>(Wrap(px / tp, threads_x)),
              cy = static_cast<int>(Wrap(py / tp, threads_y));
    const float fx = ((px % tp) + 0.5f) / tp, fy = ((py % tp) + 0.5f) / tp;
    const bool warp_up = o.twill ? Wrap(cx - cy, 3) < 2 : (cx + cy) % 2 == 0;
    Rgb colour;
    float shade;
    if (warp_up) {  // vertical thread on top: rounded across x, dips at the cell's ends
      colour = thread_colour(cx, true);
      shade = (0.62f + 0.38f * std::sin(kPi * fx)) * (0.86f + 0.14f * std::sin(kPi * fy));
      shade *= 0.9f + 0.2f * ValueNoise(cx + 0.5f, py * slubs_y / size.height, slub_seed, threads_x, slubs_y);
    } else {
      colour = thread_colour(cy, false);
      shade = (0.62f + 0.38f * std::sin(kPi * fy)) * (0.86f + 0.14f * std::sin(kPi * fx));
      shade *=
          0.9f + 0.2f * ValueNoise(px * slubs_x / size.width, cy + 0.5f, slub_seed + 1, slubs_x, threads_y);
    }
    shade *= 0.94f + 0.12f * Unit(HashCell(px, py, fuzz_seed));
    const float fx4 = static_cast<float>(px) / size.width * 4.0f,
                fy4 = static_cast<float>(py) / size.height * 4.0f;
    shade *= 1.0f + 0.08f * Fbm(fx4, fy4, seed, 3, 0.5f, 4, 4);
    // Pilling: small fuzz balls, lighter or darker, a few per hundred cells.
    const int bx = px / (3 * tp), by = py / (3 * tp);
    const uint64_t ph = HashCell(bx, by, pill_seed);
    if (Unit(ph) < 0.06f) {
      const float ox = (bx + 0.2f + 0.6f * Unit(Hash64(ph))) * 3 * tp,
                  oy = (by + 0.2f + 0.6f * Unit(Hash64(ph + 1))) * 3 * tp;
      const float r = 0.5f * tp + 1.0f;
      const float d2 = (px + 0.5f - ox) * (px + 0.5f - ox) + (py + 0.5f - oy) * (py + 0.5f - oy);
      if (d2 < r * r) shade *= (ph & 1u) ? 1.3f : 0.6f;
    }
    return Rgb(colour * shade);
  });
}

void CarpetOptions::Check() const {
  CheckColour("rgb", rgb);
  if (tiles < 1 || tiles > 64) throw InputError("tiles = " + std::to_string(tiles) + ": must be in 1..64");
  if (!(flecks >= 0.0f) || flecks > 20.0f)
    throw InputError("flecks = " + FormatNumber(flecks) + ": must be in [0, 20]");
}

cv::Mat CarpetTexture(cv::Size size, uint64_t seed, const CarpetOptions& o) {
  o.Check();
  CheckSize(size, 1, "carpet");
  const float tile_w = static_cast<float>(size.width) / o.tiles,
              tile_h = static_cast<float>(size.height) / o.tiles;
  const uint64_t loop_seed = Hash64(seed ^ 0x100bULL), fleck_seed = Hash64(seed ^ 0xf1ecULL);
  const Rgb accent = Clamp01(Rgb(o.rgb.z(), o.rgb.x(), o.rgb.y()) * 1.6f + Rgb::Constant(0.08f));
  constexpr int kLoop = 3;  // loop pitch, pixels
  return ShadePixels(size, [&](int px, int py) {
    const int tx = static_cast<int>(px / tile_w), ty = static_cast<int>(py / tile_h);
    const bool turned = (tx + ty) % 2 == 1;
    const int a = turned ? py : px, b = turned ? px : py;  // rows of loops run along a
    const int la = a / kLoop, lb = b / kLoop;
    const float fa = ((a % kLoop) + 0.5f) / kLoop, fb = ((b % kLoop) + 0.5f) / kLoop;
    const uint64_t lh = HashCell(la + (turned ? 100000 : 0), lb, loop_seed);
    float shade = 0.78f + 0.3f * Unit(lh);
    shade *= 0.8f + 0.2f * std::sin(kPi * fa) * std::sin(kPi * fb);
    if (lb % 2 == 0) shade *= 0.93f;  // tufting rows
    const float x = static_cast<float>(px) / size.width, y = static_cast<float>(py) / size.height;
    shade *= 1.0f + 0.10f * Fbm(x * 6.0f, y * 6.0f, seed, 4, 0.5f, 6, 6);
    const float tile_edge =
        std::min({px - tx * tile_w, (tx + 1) * tile_w - px, py - ty * tile_h, (ty + 1) * tile_h - py});
    if (tile_edge <= 1.0f) shade *= 0.75f;  // the first and last pixel of a tile: seams wrap cleanly
    Rgb colour = o.rgb;
    const uint64_t fh = HashCell(px / kLoop, py / kLoop, fleck_seed);
    const float f = Unit(fh);
    if (f < 0.015f * o.flecks)
      colour = accent;
    else if (f < 0.04f * o.flecks)
      colour = Clamp01(o.rgb * ((fh & 1u) ? 1.7f : 0.45f));
    return Rgb(colour * shade);
  });
}

void PlasterOptions::Check() const {
  CheckColour("rgb", rgb);
  if (seams_x < 0 || seams_x > 64)
    throw InputError("seams_x = " + std::to_string(seams_x) + ": must be in 0..64");
  if (seams_y < 0 || seams_y > 64)
    throw InputError("seams_y = " + std::to_string(seams_y) + ": must be in 0..64");
  if (!(stains >= 0.0f) || stains > 20.0f)
    throw InputError("stains = " + FormatNumber(stains) + ": must be in [0, 20]");
  if (!(speckles >= 0.0f) || speckles > 20.0f)
    throw InputError("speckles = " + FormatNumber(speckles) + ": must be in [0, 20]");
}

cv::Mat PlasterTexture(cv::Size size, uint64_t seed, const PlasterOptions& o) {
  o.Check();
  CheckSize(size, 1, "plaster");
  const int w = size.width, h = size.height;
  const float px_scale = std::max(w, h) / 512.0f;
  struct Stain {
    float x, y, r, strength;
    Rgb tint;
  };
  Rng rng(seed);
  std::vector<Stain> stains;
  const int stain_count = static_cast<int>(4.0f * o.stains + rng.Uniform());
  for (int i = 0; i < stain_count; ++i)
    stains.push_back(
        {static_cast<float>(rng.Uniform(0, w)), static_cast<float>(rng.Uniform(0, h)),
         static_cast<float>(rng.Uniform(15, 70)) * px_scale, static_cast<float>(rng.Uniform(0.02, 0.06)),
         Rgb(1.0f, static_cast<float>(rng.Uniform(0.96, 1.0)), static_cast<float>(rng.Uniform(0.85, 0.97)))});
  const uint64_t speck_seed = Hash64(seed ^ 0x5bec4ULL), stipple_seed = Hash64(seed ^ 0x571ULL);
  constexpr int kSpeckCell = 7;
  const int speck_cells_x = std::max(1, w / kSpeckCell), speck_cells_y = std::max(1, h / kSpeckCell);
  const float speck_w = static_cast<float>(w) / speck_cells_x,
              speck_h = static_cast<float>(h) / speck_cells_y;
  const int stipple_x = std::max(1, w / 3), stipple_y = std::max(1, h / 3);
  return ShadePixels(size, [&](int px, int py) {
    const float x = (px + 0.5f) / w, y = (py + 0.5f) / h;
    float shade = 1.0f + 0.035f * Fbm(x * 3.0f, y * 3.0f, seed, 4, 0.5f, 3, 3);
    shade *=
        1.0f + 0.05f * (ValueNoise(x * stipple_x, y * stipple_y, stipple_seed, stipple_x, stipple_y) - 0.5f);
    Rgb tint = Rgb::Ones();
    for (const Stain& s : stains) {
      const float dx = WrappedDistance(px + 0.5f, s.x, static_cast<float>(w));
      const float dy = WrappedDistance(py + 0.5f, s.y, static_cast<float>(h));
      const float d = std::sqrt(dx * dx + dy * dy) / s.r;
      if (d > 1.6f) continue;
      const float edge = d + 0.35f * Fbm(x * 12.0f, y * 12.0f, speck_seed + 5, 3, 0.5f, 12, 12);
      const float amount =
          Smoothstep(1.0f, 0.5f, edge) * s.strength + Smoothstep(1.05f, 0.95f, edge) * 0.3f * s.strength;
      shade *= 1.0f - amount;
      tint = tint.cwiseProduct(Rgb::Ones() + (s.tint - Rgb::Ones()) * Smoothstep(1.0f, 0.4f, edge));
    }
    // Speckles: at most one small dot per cell, checked in the 3x3 neighbouring cells.
    const int sx = static_cast<int>(px / speck_w), sy = static_cast<int>(py / speck_h);
    for (int j = sy - 1; j <= sy + 1; ++j)
      for (int i = sx - 1; i <= sx + 1; ++i) {
        const uint64_t hh = HashCell(Wrap(i, speck_cells_x), Wrap(j, speck_cells_y), speck_seed);
        if (Unit(hh) >= 0.09f * o.speckles) continue;
        const float cx = (i + Unit(Hash64(hh))) * speck_w, cy = (j + Unit(Hash64(hh + 1))) * speck_h;
        const float r = (0.7f + 1.6f * Unit(Hash64(hh + 2))) * std::max(1.0f, px_scale * 0.7f);
        const float d2 = (px + 0.5f - cx) * (px + 0.5f - cx) + (py + 0.5f - cy) * (py + 0.5f - cy);
        if (d2 < r * r) shade *= (hh & 3u) == 0 ? 1.07f : 0.72f + 0.12f * Unit(Hash64(hh + 3));
      }
    auto seam = [](float pos, int count, float extent) {
      if (count == 0) return 1.0f;
      const float spacing = extent / count;
      const float d = (Frac(pos / spacing - 0.5f) - 0.5f) * spacing;  // signed distance to the seam
      if (std::abs(d) < 1.0f) return 0.9f;
      if (d > 1.0f && d < 2.5f) return 1.03f;
      return 1.0f;
    };
    shade *=
        seam(px + 0.5f, o.seams_x, static_cast<float>(w)) * seam(py + 0.5f, o.seams_y, static_cast<float>(h));
    return Rgb(o.rgb.cwiseProduct(tint) * shade);
  });
}

void MetalOptions::Check() const {
  CheckColour("rgb", rgb);
  if (!(brushed >= 0.0f) || brushed > 1.0f)
    throw InputError("brushed = " + FormatNumber(brushed) + ": must be in [0, 1]");
  if (!(scratches >= 0.0f) || scratches > 20.0f)
    throw InputError("scratches = " + FormatNumber(scratches) + ": must be in [0, 20]");
}

cv::Mat MetalTexture(cv::Size size, uint64_t seed, const MetalOptions& o) {
  o.Check();
  CheckSize(size, 1, "metal");
  const int w = size.width, h = size.height;
  const uint64_t streak_seed = Hash64(seed ^ 0x57ULL), grain_seed = Hash64(seed ^ 0x6aULL);
  const int grain_x = std::max(1, w / 2), grain_y = std::max(1, h / 2);
  cv::Mat image = ShadePixels(size, [&](int px, int py) {
    const float x = (px + 0.5f) / w, y = (py + 0.5f) / h;
    float shade = 1.0f + 0.06f * Fbm(x * 2.0f, y * 2.0f, seed, 3, 0.5f, 2, 2);
    shade *= 1.0f +
             o.brushed * (0.10f * (ValueNoise(x * 3.0f, py + 0.5f, streak_seed, 3, h) - 0.5f) +
                          0.08f * (ValueNoise(x * 29.0f, (py + 0.5f) * 1.7f, streak_seed + 1, 29, 0) - 0.5f));
    shade *= 1.0f + (1.0f - 0.6f * o.brushed) * 0.10f *
                        (ValueNoise(x * grain_x, y * grain_y, grain_seed, grain_x, grain_y) - 0.5f);
    return Rgb(o.rgb * shade);
  });
  Rng rng(seed ^ 0x5c2a7cULL);
  const int count = static_cast<int>(std::sqrt(static_cast<double>(w) * h) / 512.0 * 40.0 * o.scratches);
  for (int i = 0; i < count; ++i) {
    const double angle = o.brushed > 0.5f && rng.Chance(0.7) ? rng.Uniform(-0.15, 0.15) : rng.Uniform(0, kPi);
    const double length = rng.Uniform(8, 60) * std::max(w, h) / 512.0;
    const cv::Point2d a(rng.Uniform(0, w), rng.Uniform(0, h));
    const cv::Point2d b = a + length * cv::Point2d(std::cos(angle), std::sin(angle));
    cv::line(image, a, b, Bgr(Clamp01(o.rgb * (rng.Chance(0.5) ? 1.35f : 0.65f))), 1, cv::LINE_AA);
  }
  for (int i = 0; i < count / 2; ++i)
    cv::circle(image, cv::Point(rng.Int(0, w - 1), rng.Int(0, h - 1)), rng.Int(1, 2),
               Bgr(Clamp01(o.rgb * 0.55f)), cv::FILLED, cv::LINE_AA);
  return image;
}

cv::Mat CheckerTexture(cv::Size size, int cells, const Rgb& rgb_a, const Rgb& rgb_b) {
  CheckSize(size, 1, "checker");
  if (cells < 1) throw InputError("checker cells = " + std::to_string(cells) + ": must be >= 1");
  CheckColour("rgb_a", rgb_a);
  CheckColour("rgb_b", rgb_b);
  const double cell = static_cast<double>(size.width) / cells;
  const cv::Vec3b a = ToBgr(rgb_a), b = ToBgr(rgb_b);
  cv::Mat image(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      image.at<cv::Vec3b>(y, x) = (static_cast<int>(x / cell) + static_cast<int>(y / cell)) % 2 == 0 ? a : b;
  return image;
}

cv::Mat CardboardTexture(cv::Size size, uint64_t seed) {
  CheckSize(size, 16, "cardboard");
  const int w = size.width, h = size.height;
  const Rgb kraft(0.68f, 0.52f, 0.34f);
  const uint64_t fibre_seed = Hash64(seed ^ 0xf1bULL);
  const int flutes = std::max(1, h / 9), fibres_x = std::max(1, w / 40);
  cv::Mat image = ShadePixels(size, [&](int px, int py) {
    const float x = (px + 0.5f) / w, y = (py + 0.5f) / h;
    float shade = 1.0f + 0.07f * Fbm(x * 3.0f, y * 3.0f, seed, 4, 0.5f, 3, 3);
    shade *= 1.0f + 0.10f * (ValueNoise(x * fibres_x, (py + 0.5f) / 1.5f, fibre_seed, fibres_x, 0) - 0.5f);
    shade *= 1.0f + 0.025f * std::sin(2.0f * kPi * y * flutes);
    if (Unit(HashCell(px / 2, py / 2, fibre_seed + 9)) < 0.004f) shade *= 0.6f;
    return Rgb(kraft * shade);
  });
  Rng rng(seed);
  const double s = std::min(w, h) / 512.0;
  // Packing tape across the middle: translucent, glossy streaks, crisp edges.
  const int tape_y0 = static_cast<int>(h * rng.Uniform(0.38, 0.45)),
            tape_y1 = tape_y0 + static_cast<int>(h * 0.14);
  const Rgb tape(0.80f, 0.66f, 0.46f);
  for (int y = tape_y0; y < std::min(h, tape_y1); ++y) {
    cv::Vec3b* row = image.ptr<cv::Vec3b>(y);
    const float gloss = 1.0f + 0.12f * std::sin(0.21f * y) * std::sin(0.05f * y + 1.0f);
    for (int x = 0; x < w; ++x)
      for (int ch = 0; ch < 3; ++ch)
        row[x][ch] = ToByte((0.4f * row[x][ch] / 255.0f + 0.6f * tape[2 - ch]) * gloss);
  }
  cv::line(image, {0, tape_y0}, {w - 1, tape_y0}, Bgr(kraft * 0.6f), 1);
  cv::line(image, {0, tape_y1}, {w - 1, tape_y1}, Bgr(kraft * 0.6f), 1);
  // Printed marks in dark ink: arrows, "this side up", a fragile box, codes.
  const Rgb ink(0.16f, 0.11f, 0.08f);
  const int thick = std::max(1, static_cast<int>(3 * s));
  for (int k = 0; k < 2; ++k) {
    const cv::Point base(static_cast<int>(w * (0.08 + 0.12 * k)), static_cast<int>(h * 0.3));
    const int len = static_cast<int>(h * 0.16);
    cv::arrowedLine(image, base, base - cv::Point(0, len), Bgr(ink), thick, cv::LINE_AA, 0, 0.35);
  }
  FitText(image, Line(rng, w / 2, cv::FONT_HERSHEY_DUPLEX, 1.0, 2, true),
          cv::Rect(static_cast<int>(w * 0.32), static_cast<int>(h * 0.1), static_cast<int>(w * 0.6),
                   static_cast<int>(h * 0.08)),
          ink, cv::FONT_HERSHEY_DUPLEX, std::max(1, static_cast<int>(2 * s)));
  const cv::Rect fragile(static_cast<int>(w * 0.55), static_cast<int>(h * 0.24), static_cast<int>(w * 0.35),
                         static_cast<int>(h * 0.09));
  const Rgb red(0.62f, 0.12f, 0.10f);
  cv::rectangle(image, fragile, Bgr(red), thick, cv::LINE_AA);
  const cv::Rect inside(fragile.x + 4, fragile.y + 4, fragile.width - 8, fragile.height - 8);
  FitText(image, Word(rng, 7, true), inside, red, cv::FONT_HERSHEY_SIMPLEX, std::max(1, static_cast<int>(2 * s)));
  // Shipping label: white paper, barcode, address lines.
  const cv::Rect label(static_cast<int>(w * rng.Uniform(0.08, 0.4)), static_cast<int>(h * 0.64),
                       static_cast<int>(w * 0.5), static_cast<int>(h * 0.3));
  cv::rectangle(image, label, Bgr(Rgb(0.93f, 0.92f, 0.88f)), cv::FILLED);
  cv::rectangle(image, label, Bgr(Rgb(0.3f, 0.3f, 0.3f)), 1);
  int bx = label.x + label.width / 12;
  const int bar_top = label.y + label.height / 10, bar_bottom = label.y + label.height * 4 / 10;
  while (bx < label.x + label.width * 11 / 12) {
    const int bw = std::max(1, static_cast<int>(rng.Int(1, 3) * s));
    cv::rectangle(image, cv::Point(bx, bar_top), cv::Point(bx + bw - 1, bar_bottom),
                  Bgr(Rgb::Constant(0.05f)), cv::FILLED);
    bx += bw + std::max(1, static_cast<int>(rng.Int(1, 3) * s));
  }
  TextBlock(image,
            cv::Rect(label.x + label.width / 12, bar_bottom + 2, label.width * 5 / 6, label.height / 2 - 4),
            rng, Rgb::Constant(0.1f), std::max(4.0, 7 * s), cv::FONT_HERSHEY_SIMPLEX, 1.8);
  return image;
}

// ---- Printed and displayed images ---------------------------------------------------------------

namespace {

// A landscape picture: sky gradient, sun, noisy mountain ridges, a lake.
void Landscape(cv::Mat& image, const cv::Rect& r, Rng& rng) {
  cv::Mat roi = image(r);
  const Rgb sky_top(0.25f, 0.45f, 0.80f), sky_bottom(0.85f, 0.80f, 0.70f);
  for (int y = 0; y < r.height; ++y)
    cv::line(roi, {0, y}, {r.width - 1, y}, Bgr(sky_top + (sky_bottom - sky_top) * (1.0f * y / r.height)), 1);
  cv::circle(roi,
             cv::Point(static_cast<int>(r.width * rng.Uniform(0.2, 0.8)), static_cast<int>(r.height * 0.25)),
             std::max(2, r.height / 10), Bgr(Rgb(1.0f, 0.9f, 0.5f)), cv::FILLED, cv::LINE_AA);
  const uint64_t seed = rng.Next();
  for (int layer = 0; layer < 3; ++layer) {
    std::vector<cv::Point> ridge;
    const double base = r.height * (0.45 + 0.15 * layer);
    for (int x = 0; x <= r.width; x += 2) {
      const float n = Fbm(x * 6.0f / r.width, layer * 3.1f, seed + static_cast<uint64_t>(layer), 4);
      ridge.emplace_back(x, static_cast<int>(base - n * r.height * 0.2));
    }
    ridge.emplace_back(r.width, r.height);
    ridge.emplace_back(0, r.height);
    const float k = 0.35f + 0.2f * layer;
    cv::fillPoly(roi, std::vector<std::vector<cv::Point>>{ridge},
                 Bgr(Rgb(0.25f * k, 0.45f * k + 0.1f, 0.3f * k)), cv::LINE_AA);
  }
  for (int i = 0; i < 12; ++i) {  // trees
    const int x = rng.Int(0, r.width - 1), y = static_cast<int>(r.height * rng.Uniform(0.8, 0.98));
    const int th = std::max(3, static_cast<int>(r.height * rng.Uniform(0.06, 0.14)));
    std::vector<cv::Point> tree = {{x, y - th}, {x - th / 3, y}, {x + th / 3, y}};
    cv::fillPoly(roi, std::vector<std::vector<cv::Point>>{tree}, Bgr(Rgb(0.08f, 0.25f, 0.1f)), cv::LINE_AA);
  }
}

// Abstract composition: overlapping circles, rectangles and triangles.
void Abstract(cv::Mat& image, const cv::Rect& r, Rng& rng) {
  cv::Mat roi = image(r);
  roi.setTo(Bgr(Rgb::Constant(static_cast<float>(rng.Uniform(0.1, 0.95)))));
  for (int i = 0; i < 14; ++i) {
    const cv::Point c(rng.Int(0, r.width - 1), rng.Int(0, r.height - 1));
    const int size = std::max(2, static_cast<int>(std::min(r.width, r.height) * rng.Uniform(0.06, 0.3)));
    const cv::Scalar colour = Bgr(Ink(rng));
    switch (rng.Int(0, 2)) {
      case 0: cv::circle(roi, c, size, colour, cv::FILLED, cv::LINE_AA); break;
      case 1: cv::rectangle(roi, c, c + cv::Point(size, size * 2 / 3), colour, cv::FILLED); break;
      default: {
        std::vector<cv::Point> tri = {c, c + cv::Point(size, 0), c + cv::Point(size / 2, -size)};
        cv::fillPoly(roi, std::vector<std::vector<cv::Point>>{tri}, colour, cv::LINE_AA);
      }
    }
  }
}

void BarChart(cv::Mat& image, const cv::Rect& r, Rng& rng, const Rgb& axis, const Rgb& a, const Rgb& b) {
  const int bars = rng.Int(5, 9);
  const int step = r.width / (bars + 1);
  cv::line(image, {r.x, r.y}, {r.x, r.br().y}, Bgr(axis), 1);
  cv::line(image, {r.x, r.br().y}, {r.br().x, r.br().y}, Bgr(axis), 1);
  for (int i = 0; i < bars; ++i) {
    const int bh = static_cast<int>(r.height * rng.Uniform(0.15, 0.95));
    const int x = r.x + step / 2 + i * step;
    cv::rectangle(image, cv::Point(x, r.br().y - bh), cv::Point(x + step * 2 / 3, r.br().y - 1),
                  Bgr(i % 2 ? a : b), cv::FILLED);
  }
}

}  // namespace

cv::Mat PosterTexture(cv::Size size, uint64_t seed) {
  CheckSize(size, 16, "poster");
  const int w = size.width, h = size.height;
  Rng rng(seed);
  const bool dark = rng.Chance(0.35);
  const Rgb background =
      dark ? Jitter(Rgb(0.12f, 0.14f, 0.2f), rng, 0.3) : Jitter(Rgb(0.95f, 0.93f, 0.88f), rng, 0.05);
  const Rgb text = dark ? Rgb(0.92f, 0.92f, 0.9f) : Rgb(0.12f, 0.12f, 0.14f);
  const Rgb primary = Ink(rng), secondary = Ink(rng), accent = Ink(rng);
  cv::Mat image(size, CV_8UC3, Bgr(background));
  const int m = std::max(2, w / 20);
  const int inner = w - 2 * m;
  const double glyph = std::max(3.0, std::min(w, h) / 75.0);
  // Title bar.
  const int bar_h = h / 9;
  cv::rectangle(image, cv::Rect(m, m, inner, bar_h), Bgr(primary), cv::FILLED);
  FitText(image, Line(rng, inner, cv::FONT_HERSHEY_DUPLEX, 1.0, 2, true).substr(0, 18),
          cv::Rect(m + m / 2, m + bar_h / 6, inner - m, bar_h * 2 / 3), Rgb::Ones(), cv::FONT_HERSHEY_DUPLEX,
          std::max(1, w / 200));
  int y = m + bar_h + m / 2;
  cv::putText(image,
              Line(rng, inner, cv::FONT_HERSHEY_SIMPLEX, ScaleFor(cv::FONT_HERSHEY_SIMPLEX, glyph * 1.6), 1),
              {m, y + static_cast<int>(glyph * 1.6)}, cv::FONT_HERSHEY_SIMPLEX,
              ScaleFor(cv::FONT_HERSHEY_SIMPLEX, glyph * 1.6), Bgr(secondary), 1, cv::LINE_AA);
  y += static_cast<int>(glyph * 3);
  // Picture on one side, text on the other.
  const int pic_w = inner * 11 / 20, pic_h = h * 3 / 10;
  const bool pic_left = rng.Chance(0.5);
  const cv::Rect picture = cv::Rect(pic_left ? m : w - m - pic_w, y, pic_w, pic_h) & cv::Rect(0, 0, w, h);
  const bool landscape = rng.Chance(0.5);
  if (picture.width > 2 && picture.height > 2) {
    if (landscape)
      Landscape(image, picture, rng);
    else
      Abstract(image, picture, rng);
    cv::rectangle(image, picture, Bgr(text), 1);
  }
  const int text_x = pic_left ? m + pic_w + m / 2 : m;
  TextBlock(image, cv::Rect(text_x, y, inner - pic_w - m / 2, pic_h), rng, text, glyph);
  y += pic_h + m / 2;
  // Three coloured blocks with a big number and a caption.
  const int block_w = (inner - m) / 3, block_h = h / 9;
  for (int i = 0; i < 3; ++i) {
    const cv::Rect block(m + i * (block_w + m / 2), y, block_w, block_h);
    const Rgb c = i == 0 ? primary : i == 1 ? secondary : accent;
    cv::rectangle(image, block, Bgr(c), cv::FILLED);
    FitText(image, std::to_string(rng.Int(2, 99)) + (rng.Chance(0.5) ? "%" : ""),
            cv::Rect(block.x + block_w / 10, block.y + block_h / 8, block_w * 4 / 10, block_h * 6 / 10),
            Rgb::Ones(), cv::FONT_HERSHEY_DUPLEX, std::max(1, w / 250));
    TextBlock(image,
              cv::Rect(block.x + block_w / 2, block.y + block_h / 10, block_w / 2 - 2, block_h * 8 / 10), rng,
              Rgb::Ones(), glyph * 0.8, cv::FONT_HERSHEY_SIMPLEX, 1.7);
  }
  y += block_h + m / 2;
  // Two columns of text and a bar chart.
  const int footer_h = h / 14;
  const int rest = h - m - footer_h - y - m / 2;
  if (rest > 4 * glyph) {
    const int col_w = (inner - m) / 3;
    TextBlock(image, cv::Rect(m, y, col_w, rest), rng, text, glyph);
    TextBlock(image, cv::Rect(m + col_w + m / 2, y, col_w, rest), rng, text, glyph);
    BarChart(image, cv::Rect(m + 2 * (col_w + m / 2), y + rest / 8, col_w, rest * 7 / 8), rng, text, primary,
             accent);
  }
  // Footer with logos and fine print.
  const cv::Rect footer(m, h - m - footer_h, inner, footer_h);
  cv::rectangle(image, footer, Bgr(secondary), cv::FILLED);
  for (int i = 0; i < 3; ++i)
    cv::circle(image,
               cv::Point(footer.x + footer_h * (i + 1) - footer_h / 2 + i * 4, footer.y + footer_h / 2),
               footer_h / 3, Bgr(i == 1 ? accent : Rgb::Ones()), cv::FILLED, cv::LINE_AA);
  TextBlock(image,
            cv::Rect(footer.x + footer_h * 3 + 12, footer.y + 2, inner - footer_h * 3 - 16, footer_h - 4),
            rng, Rgb::Ones(), glyph * 0.75, cv::FONT_HERSHEY_SIMPLEX, 1.6);
  return image;
}

namespace {

// One application window with content of a random kind.
void Window(cv::Mat& image, const cv::Rect& r, Rng& rng, double glyph) {
  const cv::Rect shadow = r + cv::Point(4, 4);
  cv::Mat roi = image(shadow & cv::Rect(0, 0, image.cols, image.rows));
  roi *= 0.6;
  const int title_h = std::max(6, static_cast<int>(glyph * 2.2));
  const int kind = rng.Int(0, 4);
  const bool dark = kind == 0 || kind == 2;
  const Rgb body = kind == 0   ? Rgb(0.12f, 0.13f, 0.16f)
                   : kind == 2 ? Rgb(0.03f, 0.03f, 0.04f)
                               : Rgb(0.97f, 0.97f, 0.96f);
  cv::rectangle(image, r, Bgr(body), cv::FILLED);
  const Rgb title_bg = dark ? Rgb(0.22f, 0.23f, 0.27f) : Jitter(Rgb(0.82f, 0.84f, 0.88f), rng, 0.05);
  cv::rectangle(image, cv::Rect(r.x, r.y, r.width, title_h), Bgr(title_bg), cv::FILLED);
  const Rgb title_ink = dark ? Rgb::Constant(0.85f) : Rgb::Constant(0.15f);
  const double title_scale = ScaleFor(cv::FONT_HERSHEY_SIMPLEX, glyph);
  cv::putText(image, Line(rng, r.width / 2, cv::FONT_HERSHEY_SIMPLEX, title_scale, 1),
              {r.x + title_h, r.y + title_h * 3 / 4}, cv::FONT_HERSHEY_SIMPLEX, title_scale, Bgr(title_ink),
              1, cv::LINE_AA);
  const std::array<Rgb, 3> buttons = {Rgb(0.9f, 0.3f, 0.25f), Rgb(0.95f, 0.75f, 0.2f),
                                      Rgb(0.3f, 0.75f, 0.3f)};
  for (int i = 0; i < 3; ++i)
    cv::circle(image, cv::Point(r.br().x - title_h * (i + 1) + title_h / 2, r.y + title_h / 2),
               std::max(2, title_h / 4), Bgr(buttons[static_cast<size_t>(i)]), cv::FILLED, cv::LINE_AA);
  const cv::Rect content(r.x + 4, r.y + title_h + 3, r.width - 8, r.height - title_h - 6);
  if (content.width < 8 || content.height < 8) return;
  const double scale = ScaleFor(cv::FONT_HERSHEY_SIMPLEX, glyph);
  const int step = static_cast<int>(glyph * 1.9);
  if (kind == 0 || kind == 2) {  // code editor or terminal
    const int gutter = kind == 0 ? static_cast<int>(glyph * 3) : 0;
    int indent = 0, number = rng.Int(1, 300);
    for (int y = content.y + static_cast<int>(glyph); y < content.br().y; y += step) {
      if (kind == 0) {
        cv::putText(image, std::to_string(number++), {content.x, y}, cv::FONT_HERSHEY_SIMPLEX, scale * 0.8,
                    Bgr(Rgb::Constant(0.45f)), 1, cv::LINE_AA);
        indent = std::clamp(indent + rng.Int(-1, 1), 0, 4);
      }
      if (rng.Chance(0.12)) continue;  // blank line
      int x = content.x + gutter + indent * static_cast<int>(glyph * 1.5);
      if (kind == 2 && rng.Chance(0.4)) {
        cv::putText(image, "$", {x, y}, cv::FONT_HERSHEY_SIMPLEX, scale, Bgr(Rgb(0.4f, 0.9f, 0.4f)), 1,
                    cv::LINE_AA);
        x += static_cast<int>(glyph * 1.3);
      }
      const int tokens = rng.Int(1, 6);
      for (int t = 0; t < tokens && x < content.br().x - 10; ++t) {
        const std::string word = Word(rng, rng.Int(2, 8), false) + (rng.Chance(0.3) ? "()" : "");
        const Rgb ink =
            kind == 2
                ? Rgb(0.75f, 0.78f, 0.75f)
                : std::array<Rgb, 4>{Rgb(0.55f, 0.65f, 0.95f), Rgb(0.85f, 0.6f, 0.4f), Rgb(0.8f, 0.8f, 0.82f),
                                     Rgb(0.75f, 0.5f, 0.85f)}[static_cast<size_t>(rng.Int(0, 3))];
        int baseline = 0;
        const int tw = cv::getTextSize(word, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline).width;
        if (x + tw > content.br().x) break;
        cv::putText(image, word, {x, y}, cv::FONT_HERSHEY_SIMPLEX, scale, Bgr(ink), 1, cv::LINE_AA);
        x += tw + static_cast<int>(glyph * 0.8);
      }
    }
  } else if (kind == 1) {  // document
    cv::putText(image, Line(rng, content.width * 2 / 3, cv::FONT_HERSHEY_DUPLEX, scale * 1.5, 1),
                {content.x + 4, content.y + static_cast<int>(glyph * 2)}, cv::FONT_HERSHEY_DUPLEX,
                scale * 1.5, Bgr(Rgb::Constant(0.1f)), 1, cv::LINE_AA);
    TextBlock(image,
              cv::Rect(content.x + 4, content.y + static_cast<int>(glyph * 3), content.width - 8,
                       content.height - static_cast<int>(glyph * 3)),
              rng, Rgb::Constant(0.15f), glyph);
  } else if (kind == 3) {  // spreadsheet
    const int col_w = std::max(8, static_cast<int>(glyph * 7));
    for (int y = content.y; y < content.br().y; y += step) {
      cv::line(image, {content.x, y}, {content.br().x - 1, y}, Bgr(Rgb::Constant(0.8f)), 1);
      for (int x = content.x; x + col_w < content.br().x; x += col_w) {
        if (y == content.y) {
          cv::rectangle(image, cv::Rect(x, y, col_w, step), Bgr(Rgb::Constant(0.88f)), cv::FILLED);
        } else if (y + step < content.br().y && rng.Chance(0.8)) {
          cv::putText(image, std::to_string(rng.Int(0, 99999)), {x + 2, y + step - 3},
                      cv::FONT_HERSHEY_SIMPLEX, scale * 0.9, Bgr(Rgb::Constant(0.1f)), 1, cv::LINE_AA);
        }
      }
    }
    for (int x = content.x; x < content.br().x; x += col_w)
      cv::line(image, {x, content.y}, {x, content.br().y - 1}, Bgr(Rgb::Constant(0.8f)), 1);
  } else {  // chart
    BarChart(image, cv::Rect(content.x + 8, content.y + 8, content.width / 2 - 12, content.height - 16), rng,
             Rgb::Constant(0.3f), Ink(rng), Ink(rng));
    std::vector<cv::Point> curve;
    double v = 0.5;
    for (int x = content.x + content.width / 2; x < content.br().x - 4; x += 3) {
      v = std::clamp(v + rng.Uniform(-0.08, 0.08), 0.05, 0.95);
      curve.emplace_back(x, content.y + static_cast<int>(content.height * (1.0 - v)));
    }
    cv::polylines(image, curve, false, Bgr(Ink(rng)), 2, cv::LINE_AA);
  }
}

}  // namespace

cv::Mat ScreenTexture(cv::Size size, uint64_t seed) {
  CheckSize(size, 16, "screen");
  const int w = size.width, h = size.height;
  Rng rng(seed);
  const Rgb top = Jitter(Ink(rng), rng, 0.2), bottom = Jitter(Ink(rng), rng, 0.2) * 0.5f;
  const uint64_t wall_seed = rng.Next();
  cv::Mat image = ShadePixels(size, [&](int x, int y) {
    const float t = (y + 0.5f) / h;
    const float n = Fbm(x * 3.0f / w, y * 3.0f / h, wall_seed, 3);
    return Rgb((top + (bottom - top) * t) * (0.85f + 0.25f * n));
  });
  const double glyph = std::max(3.0, h / 70.0);
  // Desktop icons down the left edge.
  const int icon = std::max(4, static_cast<int>(glyph * 3));
  for (int i = 0; i < 5; ++i) {
    const cv::Rect r(static_cast<int>(glyph), static_cast<int>(glyph) + i * (icon * 2), icon, icon);
    cv::rectangle(image, r, Bgr(Ink(rng)), cv::FILLED);
    cv::rectangle(image, r, Bgr(Rgb::Ones()), 1);
    cv::putText(image, Word(rng, 5, false), {r.x, r.br().y + static_cast<int>(glyph * 1.2)},
                cv::FONT_HERSHEY_SIMPLEX, ScaleFor(cv::FONT_HERSHEY_SIMPLEX, glyph * 0.7), Bgr(Rgb::Ones()),
                1, cv::LINE_AA);
  }
  // Task bar with a start button, application icons and a clock.
  const int bar_h = std::max(6, static_cast<int>(glyph * 2.6));
  const cv::Rect bar(0, h - bar_h, w, bar_h);
  cv::rectangle(image, bar, Bgr(Rgb(0.12f, 0.13f, 0.16f)), cv::FILLED);
  for (int i = 0; i < 9; ++i)
    cv::rectangle(image,
                  cv::Rect(bar_h / 4 + i * bar_h * 5 / 4, bar.y + bar_h / 5, bar_h * 3 / 5, bar_h * 3 / 5),
                  Bgr(i == 0 ? Rgb(0.2f, 0.5f, 0.9f) : Ink(rng)), cv::FILLED);
  const std::string clock = std::to_string(rng.Int(7, 19)) + ":" + std::to_string(rng.Int(10, 59));
  cv::putText(image, clock, {w - static_cast<int>(glyph * 5), bar.y + bar_h * 2 / 3},
              cv::FONT_HERSHEY_SIMPLEX, ScaleFor(cv::FONT_HERSHEY_SIMPLEX, glyph), Bgr(Rgb::Ones()), 1,
              cv::LINE_AA);
  // Overlapping windows, the last one in front.
  const int windows = rng.Int(2, 3);
  for (int i = 0; i < windows; ++i) {
    const int ww = static_cast<int>(w * rng.Uniform(0.45, 0.7)),
              wh = static_cast<int>((h - bar_h) * rng.Uniform(0.45, 0.75));
    const int x = rng.Int(icon * 2, std::max(icon * 2, w - ww - 4)),
              y = rng.Int(2, std::max(2, h - bar_h - wh - 4));
    Window(image, cv::Rect(x, y, ww, wh), rng, glyph);
  }
  return image;
}

cv::Mat BookSpinesTexture(cv::Size size, uint64_t seed, int count) {
  CheckSize(size, 16, "book spines");
  if (count < 1 || count > size.width / 4)
    throw InputError("book spines count = " + std::to_string(count) + ": must be in 1..width/4 (" +
                     std::to_string(size.width / 4) + ")");
  const int w = size.width, h = size.height;
  static const std::array<Rgb, 12> kCovers = {
      Rgb(0.50f, 0.08f, 0.08f), Rgb(0.08f, 0.14f, 0.35f), Rgb(0.10f, 0.30f, 0.15f), Rgb(0.08f, 0.08f, 0.09f),
      Rgb(0.90f, 0.86f, 0.76f), Rgb(0.85f, 0.65f, 0.15f), Rgb(0.40f, 0.25f, 0.15f), Rgb(0.10f, 0.45f, 0.50f),
      Rgb(0.55f, 0.55f, 0.58f), Rgb(0.85f, 0.40f, 0.10f), Rgb(0.35f, 0.15f, 0.40f), Rgb(0.80f, 0.80f, 0.82f)};
  Rng rng(seed);
  cv::Mat image(size, CV_8UC3);
  const uint64_t cloth_seed = rng.Next();
  for (int i = 0; i < count; ++i) {
    const int x0 = i * w / count, x1 = (i + 1) * w / count, sw = x1 - x0;
    const Rgb cover = Jitter(kCovers[static_cast<size_t>(rng.Int(0, 11))], rng, 0.12);
    const bool light = cover.mean() > 0.5f;
    const Rgb ink = rng.Chance(0.4) ? Rgb(0.85f, 0.68f, 0.3f)
                    : light         ? Rgb::Constant(0.08f)
                                    : Rgb::Constant(0.95f);
    for (int y = 0; y < h; ++y) {
      cv::Vec3b* row = image.ptr<cv::Vec3b>(y);
      for (int x = x0; x < x1; ++x) {
        const float across = (x - x0 + 0.5f) / sw;
        const float shade = (0.62f + 0.38f * std::sqrt(std::sin(kPi * across))) *
                            (0.95f + 0.1f * Unit(HashCell(x / 2, y / 2, cloth_seed)));
        row[x] = ToBgr(cover * shade);
      }
    }
    cv::line(image, {x0, 0}, {x0, h - 1}, Bgr(cover * 0.3f), 1);
    // Bands at the head and foot of the spine.
    const int bands = rng.Int(0, 2);
    for (int b = 0; b < bands; ++b) {
      const int by = static_cast<int>(h * (0.05 + 0.04 * b)), bh = std::max(1, h / 90);
      cv::rectangle(image, cv::Rect(x0 + 1, by, sw - 2, bh), Bgr(ink), cv::FILLED);
      cv::rectangle(image, cv::Rect(x0 + 1, h - by - bh, sw - 2, bh), Bgr(ink), cv::FILLED);
    }
    // Vertical title, read top to bottom: drawn on its side, then turned.
    const int text_len = static_cast<int>(h * rng.Uniform(0.4, 0.65)), text_th = std::max(3, sw * 11 / 20);
    cv::Mat title(text_th, text_len, CV_8UC1, cv::Scalar(0));
    FitText(title, Word(rng, rng.Int(4, 7), rng.Chance(0.5)) + " " + Word(rng, rng.Int(3, 8), false),
            cv::Rect(0, 0, text_len, text_th), Rgb::Ones(),
            rng.Chance(0.5) ? cv::FONT_HERSHEY_SIMPLEX : cv::FONT_HERSHEY_TRIPLEX, 1);
    cv::rotate(title, title, cv::ROTATE_90_CLOCKWISE);
    const int tx = x0 + (sw - title.cols) / 2, ty = static_cast<int>(h * 0.16);
    for (int y = 0; y < title.rows && ty + y < h; ++y)
      for (int x = 0; x < title.cols; ++x) {
        const float a = title.at<uint8_t>(y, x) / 255.0f;
        if (a <= 0.0f) continue;
        cv::Vec3b& p = image.at<cv::Vec3b>(ty + y, tx + x);
        const cv::Vec3b q = ToBgr(ink);
        for (int ch = 0; ch < 3; ++ch) p[ch] = static_cast<uint8_t>(p[ch] + a * (q[ch] - p[ch]) + 0.5f);
      }
    // Publisher's mark near the foot.
    const cv::Point mark(x0 + sw / 2, static_cast<int>(h * 0.88));
    if (rng.Chance(0.5))
      cv::circle(image, mark, std::max(1, sw / 4), Bgr(ink), cv::FILLED, cv::LINE_AA);
    else
      cv::rectangle(image,
                    cv::Rect(mark.x - sw / 4, mark.y - sw / 4, std::max(1, sw / 2), std::max(1, sw / 2)),
                    Bgr(ink), cv::FILLED);
  }
  return image;
}

cv::Mat KeyboardTexture(cv::Size size, uint64_t seed) {
  CheckSize(size, 16, "keyboard");
  const int w = size.width, h = size.height;
  Rng rng(seed);
  const bool white = rng.Chance(0.3);
  const Rgb body = white ? Rgb(0.80f, 0.80f, 0.82f) : Rgb(0.10f, 0.10f, 0.11f);
  const Rgb key = white ? Rgb(0.95f, 0.95f, 0.96f) : Rgb(0.2f, 0.2f, 0.22f);
  const Rgb legend = white ? Rgb::Constant(0.2f) : Rgb::Constant(0.85f);
  cv::Mat image(size, CV_8UC3, Bgr(body));
  const double pitch = w / 18.5;
  const int rows = 6;
  const double row_h = (h - 2.0 * pitch * 0.3) / rows;
  static const char* kLegends = "QWERTYUIOPASDFGHJKLZXCVBNM1234567890";
  for (int r = 0; r < rows; ++r) {
    double x = pitch * 0.3 + (r == 2 ? pitch * 0.5 : r == 3 ? pitch * 0.75 : r == 4 ? pitch * 1.2 : 0);
    const double y = pitch * 0.3 + r * row_h;
    const int keys = r == 5 ? 8 : r == 0 ? 15 : 14 - (r > 2 ? 1 : 0);
    for (int k = 0; k < keys && x < w * 0.8; ++k) {
      const double kw = r == 5 && k == 3 ? pitch * 6 : pitch * (k == 0 && r > 0 ? 1.4 : 1.0);
      const cv::Rect cap(static_cast<int>(x + 1), static_cast<int>(y + 1), static_cast<int>(kw - 2),
                         static_cast<int>(row_h - 2));
      cv::rectangle(image, cap, Bgr(key), cv::FILLED);
      cv::rectangle(image, cap, Bgr(key * 1.25f), 1);
      cv::line(image, {cap.x + 1, cap.br().y - 1}, {cap.br().x - 1, cap.br().y - 1}, Bgr(key * 0.6f), 1);
      const std::string text(1, kLegends[rng.Int(0, 35)]);
      cv::putText(image, text, {cap.x + cap.width / 4, cap.y + cap.height * 2 / 3}, cv::FONT_HERSHEY_SIMPLEX,
                  ScaleFor(cv::FONT_HERSHEY_SIMPLEX, row_h * 0.35), Bgr(legend), 1, cv::LINE_AA);
      x += kw;
    }
  }
  // Number block.
  for (int r = 1; r < rows; ++r)
    for (int k = 0; k < 4; ++k) {
      const cv::Rect cap(static_cast<int>(w * 0.8 + k * pitch + 1),
                         static_cast<int>(pitch * 0.3 + r * row_h + 1), static_cast<int>(pitch - 2),
                         static_cast<int>(row_h - 2));
      if (cap.br().x >= w) continue;
      cv::rectangle(image, cap, Bgr(key), cv::FILLED);
      cv::putText(image, std::to_string(rng.Int(0, 9)), {cap.x + cap.width / 4, cap.y + cap.height * 2 / 3},
                  cv::FONT_HERSHEY_SIMPLEX, ScaleFor(cv::FONT_HERSHEY_SIMPLEX, row_h * 0.35), Bgr(legend), 1,
                  cv::LINE_AA);
    }
  return image;
}

cv::Mat WhiteboardTexture(cv::Size size, uint64_t seed) {
  CheckSize(size, 16, "whiteboard");
  const int w = size.width, h = size.height;
  Rng rng(seed);
  const uint64_t smudge_seed = rng.Next();
  cv::Mat image = ShadePixels(size, [&](int x, int y) {
    const float n = Fbm(x * 4.0f / w, y * 4.0f / h, smudge_seed, 4);
    return Rgb(Rgb(0.94f, 0.95f, 0.95f) * (1.0f - 0.04f * std::max(0.0f, n)));
  });
  const std::array<Rgb, 4> markers = {Rgb(0.1f, 0.1f, 0.12f), Rgb(0.1f, 0.25f, 0.7f), Rgb(0.75f, 0.12f, 0.1f),
                                      Rgb(0.1f, 0.5f, 0.2f)};
  auto marker = [&] { return markers[static_cast<size_t>(rng.Int(0, 3))]; };
  const double glyph = std::max(4.0, h / 28.0);
  const int font = cv::FONT_HERSHEY_SCRIPT_SIMPLEX;
  const int thick = std::max(1, static_cast<int>(glyph / 7));
  // Ghosts of erased writing.
  TextBlock(image, cv::Rect(w / 10, h / 6, w * 7 / 10, h * 2 / 3), rng, Rgb(0.86f, 0.87f, 0.88f), glyph, font,
            2.2);
  cv::putText(image, Line(rng, w / 2, font, ScaleFor(font, glyph * 1.6), thick * 2),
              {w / 20, static_cast<int>(glyph * 2.2)}, font, ScaleFor(font, glyph * 1.6), Bgr(marker()),
              thick * 2, cv::LINE_AA);
  TextBlock(image, cv::Rect(w / 20, static_cast<int>(glyph * 3), w * 4 / 10, h * 6 / 10), rng, marker(),
            glyph, font, 2.0);
  // A box-and-arrow diagram on the right.
  std::vector<cv::Rect> boxes;
  for (int i = 0; i < 4; ++i) {
    const cv::Rect b(static_cast<int>(w * (0.55 + 0.22 * (i % 2))),
                     static_cast<int>(h * (0.12 + 0.25 * (i / 2)) + rng.Int(0, h / 20)), w / 6, h / 8);
    boxes.push_back(b);
    const Rgb c = marker();
    cv::rectangle(image, b, Bgr(c), thick, cv::LINE_AA);
    FitText(image, Word(rng, rng.Int(3, 6), true),
            cv::Rect(b.x + b.width / 8, b.y + b.height / 4, b.width * 3 / 4, b.height / 2), c,
            cv::FONT_HERSHEY_SIMPLEX, thick);
  }
  for (size_t i = 0; i + 1 < boxes.size(); ++i) {
    const cv::Point a = (boxes[i].tl() + boxes[i].br()) / 2, b = (boxes[i + 1].tl() + boxes[i + 1].br()) / 2;
    const cv::Point dir = b - a;
    const double len = std::max(1.0, std::sqrt(1.0 * dir.dot(dir)));
    const cv::Point2d u(dir.x / len, dir.y / len);
    const double cut = boxes[i].width * 0.55;
    cv::arrowedLine(image, a + cv::Point(static_cast<int>(u.x * cut), static_cast<int>(u.y * cut)),
                    b - cv::Point(static_cast<int>(u.x * cut), static_cast<int>(u.y * cut)), Bgr(marker()),
                    thick, cv::LINE_AA, 0, 0.15);
  }
  // A sketched plot at the bottom right.
  const cv::Rect plot(w * 55 / 100, h * 65 / 100, w * 38 / 100, h * 28 / 100);
  cv::line(image, plot.tl(), {plot.x, plot.br().y}, Bgr(markers[0]), thick, cv::LINE_AA);
  cv::line(image, {plot.x, plot.br().y}, plot.br(), Bgr(markers[0]), thick, cv::LINE_AA);
  std::vector<cv::Point> curve;
  for (int i = 0; i <= 20; ++i)
    curve.emplace_back(plot.x + plot.width * i / 20,
                       plot.br().y - static_cast<int>(plot.height * (0.1 + 0.8 * (1 - std::exp(-i / 6.0))) +
                                                      rng.Int(-3, 3)));
  cv::polylines(image, curve, false, Bgr(markers[2]), thick, cv::LINE_AA);
  return image;
}

cv::Mat LeavesTexture(cv::Size size, uint64_t seed) {
  CheckSize(size, 16, "leaves");
  const int w = size.width, h = size.height;
  Rng rng(seed);
  const uint64_t shadow_seed = rng.Next();
  cv::Mat image = ShadePixels(size, [&](int x, int y) {
    const float n = Fbm(x * 4.0f / w, y * 4.0f / h, shadow_seed, 3, 0.5f, 4, 4);
    return Rgb(Rgb(0.04f, 0.10f, 0.04f) * (1.0f + 0.5f * n));
  });
  const double leaf = std::max(4.0, std::min(w, h) / 14.0);
  const int count = static_cast<int>(3.0 * w * h / (leaf * leaf));
  for (int i = 0; i < count; ++i) {
    const cv::Point2d c(rng.Uniform(0, w), rng.Uniform(0, h));
    const double len = leaf * rng.Uniform(0.6, 1.2), width = len * rng.Uniform(0.3, 0.45);
    const double angle = rng.Uniform(0, 180);
    const Rgb green(static_cast<float>(rng.Uniform(0.08, 0.3)), static_cast<float>(rng.Uniform(0.3, 0.6)),
                    static_cast<float>(rng.Uniform(0.05, 0.2)));
    const double rad = angle * kPi / 180.0;
    const cv::Point2d axis(std::cos(rad), std::sin(rad));
    // Drawn at the wrapped positions too, so the texture tiles.
    for (int oy = -1; oy <= 1; ++oy)
      for (int ox = -1; ox <= 1; ++ox) {
        const cv::Point2d p = c + cv::Point2d(ox * w, oy * h);
        if (p.x < -len || p.x > w + len || p.y < -len || p.y > h + len) continue;
        cv::ellipse(image,
                    cv::RotatedRect(p, cv::Size2f(static_cast<float>(len), static_cast<float>(width)),
                                    static_cast<float>(angle)),
                    Bgr(green), cv::FILLED, cv::LINE_AA);
        cv::ellipse(image,
                    cv::RotatedRect(p, cv::Size2f(static_cast<float>(len), static_cast<float>(width)),
                                    static_cast<float>(angle)),
                    Bgr(green * 0.6f), 1, cv::LINE_AA);
        cv::line(image, p - axis * (len * 0.45), p + axis * (len * 0.45), Bgr(Clamp01(green * 1.5f)), 1,
                 cv::LINE_AA);
      }
  }
  return image;
}

}  // namespace doe::sim
