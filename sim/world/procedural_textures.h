// Procedural albedo images for the built-in scenes: noise building blocks and textures that look
// like what they are (wood, fabric, carpet, painted plaster, posters, screens, book spines,
// cardboard, metal/plastic, ...), rich enough in corners and blobs for ORB features.
//
// Every image is 8-bit BGR (as OpenCV stores it; Texture::FromImage converts), of the requested
// size, and a pure function of its arguments: the same size, options and seed give bit-identical
// bytes. Colours are given as rgb in [0, 1]. Materials that tile on large surfaces (wood, fabric,
// carpet, plaster, metal, noise, leaves) are seamless when wrapped, as long as the size is a
// multiple of their pattern periods (thread width, tiles, ...).
// Sizes must be at least 1x1 (16x16 for the drawn ones: poster, screen, ...); otherwise InputError.
#pragma once

#include <cstdint>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "core/random.h"

namespace doe::sim {

// ---- Building blocks ----------------------------------------------------------------------------

// Hash of an integer lattice point and a seed.
uint64_t HashCell(int64_t x, int64_t y, uint64_t seed);

// The generator of the procedural content (core/random.h). Seeds are derived with Hash64.
using Rng = SplitMix64;

// Value noise in [0, 1]: random values on the integer lattice, quintic interpolation. `period_x`,
// `period_y` > 0 make it periodic (lattice indices wrap), 0 = not periodic.
float ValueNoise(float x, float y, uint64_t seed, int period_x = 0, int period_y = 0);

// Gradient (Perlin-style) noise, roughly in [-1, 1], zero on the lattice points; periods as above.
float GradientNoise(float x, float y, uint64_t seed, int period_x = 0, int period_y = 0);

// Fractal sum of `octaves` gradient noises (frequency x2, amplitude x`gain` per octave), normalised
// to roughly [-1, 1]. Periods (of the first octave) as above; they double with the frequency.
float Fbm(float x, float y, uint64_t seed, int octaves, float gain = 0.5f, int period_x = 0,
          int period_y = 0);

// ---- Materials ----------------------------------------------------------------------------------

// fBm blending two colours: a generic mottled surface (soil, stone, plain plastic).
struct NoiseOptions {
  Eigen::Vector3f rgb_a{0.3f, 0.3f, 0.3f};  // colour where the noise is low
  Eigen::Vector3f rgb_b{0.7f, 0.7f, 0.7f};  // colour where the noise is high
  int cells = 8;                            // noise cells of the first octave across the image (>= 1)
  int octaves = 5;                          // fBm octaves (1..10)
  // Throws InputError naming the bad field and its value.
  void Check() const;
};
cv::Mat NoiseTexture(cv::Size size, uint64_t seed, const NoiseOptions& options = {});

// Wood: growth rings bent by noise, fine grain streaks, pores, knots; optionally floor boards
// (planks across the image height with dark seams and staggered end joints). The grain runs along
// the image x axis.
struct WoodOptions {
  Eigen::Vector3f rgb{0.62f, 0.43f, 0.26f};  // mean colour
  int planks = 1;                            // boards across the image height (1 = one solid piece)
  float rings = 10.0f;                       // growth rings across one board (> 0)
  float knots = 1.0f;                        // mean number of knots per board and piece (>= 0)
  float contrast = 1.0f;                     // ring and grain contrast (>= 0, 1 = natural)
  // Throws InputError naming the bad field and its value.
  void Check() const;
};
cv::Mat WoodTexture(cv::Size size, uint64_t seed, const WoodOptions& options = {});

// Woven fabric: warp and weft threads (plain or twill weave) with per-thread shading and colour
// variation, slubs, fuzz and pilling; optionally a check pattern of two colours.
struct FabricOptions {
  Eigen::Vector3f rgb{0.22f, 0.30f, 0.48f};   // warp colour
  Eigen::Vector3f rgb2{0.17f, 0.23f, 0.38f};  // weft colour (and the check's second colour)
  int thread_px = 4;                          // thread width in pixels (2..32)
  bool twill = false;                         // twill (diagonal) instead of plain weave
  int check_threads = 0;                      // threads per band of a check pattern (0 = none)
  // Throws InputError naming the bad field and its value.
  void Check() const;
};
cv::Mat FabricTexture(cv::Size size, uint64_t seed, const FabricOptions& options = {});

// Carpet tiles: loop-pile speckle, tiles laid quarter-turned (visible tile grid), mottling and
// coloured flecks.
struct CarpetOptions {
  Eigen::Vector3f rgb{0.30f, 0.32f, 0.36f};  // mean colour
  int tiles = 2;                             // carpet tiles across the image (>= 1)
  float flecks = 1.0f;                       // amount of contrasting flecks (>= 0)
  // Throws InputError naming the bad field and its value.
  void Check() const;
};
cv::Mat CarpetTexture(cv::Size size, uint64_t seed, const CarpetOptions& options = {});

// Painted plaster: subtle roller texture, speckles, soft stains, faint panel seams.
struct PlasterOptions {
  Eigen::Vector3f rgb{0.86f, 0.85f, 0.80f};  // paint colour
  int seams_x = 1;                           // vertical panel seams across the image (>= 0)
  int seams_y = 0;                           // horizontal seams (>= 0; ceiling tiles use both)
  float stains = 1.0f;                       // amount of stains (>= 0)
  float speckles = 1.0f;                     // amount of speckles (>= 0)
  // Throws InputError naming the bad field and its value.
  void Check() const;
};
cv::Mat PlasterTexture(cv::Size size, uint64_t seed, const PlasterOptions& options = {});

// Brushed metal or textured plastic: streaks along x (brushed), grain, scratches, specks.
struct MetalOptions {
  Eigen::Vector3f rgb{0.62f, 0.63f, 0.65f};  // mean colour
  float brushed = 1.0f;                      // streak strength (0 = plastic, 1 = brushed metal)
  float scratches = 1.0f;                    // amount of scratches (>= 0)
  // Throws InputError naming the bad field and its value.
  void Check() const;
};
cv::Mat MetalTexture(cv::Size size, uint64_t seed, const MetalOptions& options = {});

// Cardboard: kraft fibres, faint corrugation, packing tape, printed marks and a shipping label.
cv::Mat CardboardTexture(cv::Size size, uint64_t seed);

// A checkerboard of `cells` squares across the width (square cells; exact, no anti-aliasing).
cv::Mat CheckerTexture(cv::Size size, int cells, const Eigen::Vector3f& rgb_a = {0.1f, 0.1f, 0.1f},
                       const Eigen::Vector3f& rgb_b = {0.9f, 0.9f, 0.9f});

// ---- Printed and displayed images (mapped once, not tiled) --------------------------------------

// A poster: background, title bar with large text, coloured blocks, a picture (landscape or
// abstract shapes), columns of text lines, a bar chart and a footer.
cv::Mat PosterTexture(cv::Size size, uint64_t seed);

// A computer desktop: wallpaper, task bar with icons and clock, overlapping windows (code editor,
// document, terminal, spreadsheet, chart) with title bars and lines of text.
cv::Mat ScreenTexture(cv::Size size, uint64_t seed);

// `count` book spines side by side, spine i covering x in [i W / count, (i + 1) W / count): cover
// colours, bands, vertical titles, publisher marks, rounded shading.
cv::Mat BookSpinesTexture(cv::Size size, uint64_t seed, int count);

// A keyboard's top: rows of key caps with legends on a dark body.
cv::Mat KeyboardTexture(cv::Size size, uint64_t seed);

// A used whiteboard: white with marker text lines, boxes, arrows and a diagram, faint smudges.
cv::Mat WhiteboardTexture(cv::Size size, uint64_t seed);

// Foliage: overlapping leaves of several greens with veins, on dark shadow.
cv::Mat LeavesTexture(cv::Size size, uint64_t seed);

}  // namespace doe::sim
