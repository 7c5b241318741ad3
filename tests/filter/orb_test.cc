#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "filter/matcher.h"
#include "filter/orb_extractor.h"

namespace doe::filter {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

// Blurred noise (contrast `contrast`, 0..1) with rectangles, circles and text: corners everywhere.
cv::Mat TexturedImage(int width, int height, unsigned seed, double contrast = 1.0) {
  cv::RNG rng(seed);
  cv::Mat noise(height, width, CV_8U);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat img;
  cv::GaussianBlur(noise, img, cv::Size(0, 0), 1.5);
  cv::normalize(img, img, 0, 255, cv::NORM_MINMAX);
  for (int i = 0; i < width * height / 6000; ++i) {
    const cv::Point a(rng.uniform(0, width), rng.uniform(0, height));
    const cv::Point b = a + cv::Point(rng.uniform(8, 60), rng.uniform(8, 60));
    cv::rectangle(img, a, b, cv::Scalar(rng.uniform(0, 256)), cv::FILLED);
    cv::circle(img, cv::Point(rng.uniform(0, width), rng.uniform(0, height)), rng.uniform(4, 25),
               cv::Scalar(rng.uniform(0, 256)), 2);
    cv::putText(img, "doe " + std::to_string(i), cv::Point(rng.uniform(0, width), rng.uniform(0, height)),
                cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(rng.uniform(0, 256)), 2);
  }
  if (contrast != 1.0) img.convertTo(img, CV_8U, contrast, 128.0 * (1.0 - contrast));
  return img;
}

cv::Mat Image640(unsigned seed = 1) { return TexturedImage(640, 480, seed); }

bool SameFeatures(const Features& a, const Features& b) {
  if (a.keypoints.size() != b.keypoints.size()) return false;
  for (size_t i = 0; i < a.keypoints.size(); ++i) {
    const cv::KeyPoint &p = a.keypoints[i], &q = b.keypoints[i];
    if (p.pt != q.pt || p.angle != q.angle || p.octave != q.octave || p.size != q.size ||
        p.response != q.response) {
      return false;
    }
  }
  return a.descriptors.size() == b.descriptors.size() &&
         cv::norm(a.descriptors, b.descriptors, cv::NORM_L1) == 0;
}

double RightShare(const std::vector<cv::KeyPoint>& kps, int width) {
  const auto right =
      std::count_if(kps.begin(), kps.end(), [&](const cv::KeyPoint& k) { return k.pt.x >= width / 2; });
  return kps.empty() ? 0.0 : static_cast<double>(right) / static_cast<double>(kps.size());
}

TEST(OrbExtractor, BudgetsAreAGeometricSeriesSummingToFeatures) {
  const OrbExtractor orb;
  const std::vector<int>& b = orb.level_budgets();
  ASSERT_EQ(b.size(), 8u);
  int sum = 0;
  for (size_t l = 0; l < b.size(); ++l) {
    sum += b[l];
    if (l > 0) {
      EXPECT_LT(b[l], b[l - 1]);
      EXPECT_NEAR(b[l], b[l - 1] / 1.2, 2.0);
    }
  }
  EXPECT_EQ(sum, 1000);
}

TEST(OrbExtractor, AboutTheBudgetOnATexturedImage) {
  const Features f = OrbExtractor().Extract(Image640());
  EXPECT_GE(f.keypoints.size(), 900u);
  EXPECT_LE(f.keypoints.size(), 1000u);
  OrbOptions o;
  o.features = 500;
  const Features g = OrbExtractor(o).Extract(Image640());
  EXPECT_GE(g.keypoints.size(), 450u);
  EXPECT_LE(g.keypoints.size(), 500u);
}

TEST(OrbExtractor, KeypointsAndDescriptorsAreWellFormed) {
  const cv::Mat img = Image640();
  const OrbOptions o;
  const Features f = OrbExtractor(o).Extract(img);
  ASSERT_FALSE(f.keypoints.empty());
  EXPECT_EQ(f.descriptors.type(), CV_8UC1);
  EXPECT_EQ(f.descriptors.cols, 32);
  EXPECT_EQ(f.descriptors.rows, static_cast<int>(f.keypoints.size()));
  std::vector<int> per_level(8, 0);
  int last_level = 0;
  for (const cv::KeyPoint& k : f.keypoints) {
    ASSERT_GE(k.octave, 0);
    ASSERT_LT(k.octave, 8);
    EXPECT_GE(k.octave, last_level) << "sorted by level";
    last_level = k.octave;
    ++per_level[static_cast<size_t>(k.octave)];
    const double scale = std::pow(1.2, k.octave);
    EXPECT_NEAR(k.size, 31.0 * scale, 1e-3);
    EXPECT_GE(k.angle, 0.0f);
    EXPECT_LT(k.angle, 360.0f);
    // Level-0 coordinates: inside the image, the pixel-centred position (x + 0.5) s - 0.5 of a whole
    // pixel x of its level.
    EXPECT_GE(k.pt.x, o.edge_threshold);
    EXPECT_GE(k.pt.y, o.edge_threshold);
    EXPECT_LT(k.pt.x, img.cols - o.edge_threshold);
    EXPECT_LT(k.pt.y, img.rows - o.edge_threshold);
    const double lx = (k.pt.x + 0.5) / scale - 0.5, ly = (k.pt.y + 0.5) / scale - 0.5;
    EXPECT_NEAR(lx, std::round(lx), 1e-3);
    EXPECT_NEAR(ly, std::round(ly), 1e-3);
    EXPECT_GE(k.response, o.min_fast);
  }
  const OrbExtractor orb(o);
  for (size_t l = 0; l < per_level.size(); ++l) {
    EXPECT_GT(per_level[l], 0) << "level " << l;
    EXPECT_LE(per_level[l], orb.level_budgets()[l]) << "level " << l;
  }
  // The upper levels reach far beyond the level-0 size of a patch.
  EXPECT_GT(per_level[7], orb.level_budgets()[7] / 2);
}

TEST(OrbExtractor, AnglesTurnWithTheImage) {
  // Turning the image by 90 degrees clockwise maps (x, y) to (h - 1 - y, x) and every centroid direction
  // (dx, dy) to (-dy, dx): the same keypoints come back with their angle + 90 degrees.
  const cv::Mat img = TexturedImage(481, 481, 13);
  OrbOptions o;
  o.levels = 1;
  o.features = 300;
  const Features f = OrbExtractor(o).Extract(img);
  cv::Mat turned;
  cv::rotate(img, turned, cv::ROTATE_90_CLOCKWISE);
  const Features g = OrbExtractor(o).Extract(turned);
  ASSERT_GT(f.keypoints.size(), 250u);
  int compared = 0;
  for (const cv::KeyPoint& k : f.keypoints) {
    const cv::Point2f moved(static_cast<float>(img.rows - 1) - k.pt.y, k.pt.x);
    for (const cv::KeyPoint& q : g.keypoints) {
      if (q.pt != moved) continue;
      const float diff = std::fmod(q.angle - k.angle - 90.0f + 720.0f, 360.0f);
      EXPECT_LT(std::min(diff, 360.0f - diff), 1.0f) << k.pt << ": " << k.angle << " -> " << q.angle;
      ++compared;
    }
  }
  EXPECT_GT(compared, 100);
}

TEST(OrbExtractor, QuadtreeCoversEveryCellOfAGrid) {
  const cv::Mat img = Image640(3);
  const Features f = OrbExtractor().Extract(img);
  std::vector<int> grid(16, 0);
  for (const cv::KeyPoint& k : f.keypoints) {
    ++grid[static_cast<size_t>(static_cast<int>(k.pt.y / 120) * 4 + static_cast<int>(k.pt.x / 160))];
  }
  for (size_t c = 0; c < grid.size(); ++c) EXPECT_GT(grid[c], 20) << "cell " << c;
}

TEST(OrbExtractor, SpreadsBetterThanOpenCvOrbOverUnevenTexture) {
  // Left half: strong texture; right half: the same kind of texture at 15 % contrast.
  cv::Mat img = Image640(5);
  cv::Mat right = img(cv::Rect(320, 0, 320, 480));
  TexturedImage(320, 480, 6, 0.15).copyTo(right);
  const Features ours = OrbExtractor().Extract(img);
  std::vector<cv::KeyPoint> plain;
  cv::ORB::create(1000)->detect(img, plain);
  const double ours_share = RightShare(ours.keypoints, img.cols);
  const double plain_share = RightShare(plain, img.cols);
  EXPECT_GT(ours_share, 0.2);
  EXPECT_GT(ours_share, plain_share + 0.15) << "ours " << ours_share << ", cv::ORB " << plain_share;
  EXPECT_GE(ours.keypoints.size(), 900u);
}

TEST(OrbExtractor, DeterministicAndIndependentOfThreadCount) {
  const cv::Mat img = Image640(7);
  const int threads = cv::getNumThreads();
  const OrbExtractor orb;
  cv::setNumThreads(1);
  const Features one = orb.Extract(img);
  const Features again = orb.Extract(img);
  cv::setNumThreads(2);
  const Features two = orb.Extract(img);
  cv::setNumThreads(threads);
  ASSERT_GT(one.keypoints.size(), 0u);
  EXPECT_TRUE(SameFeatures(one, again));
  EXPECT_TRUE(SameFeatures(one, two));
  cv::Mat bgr;
  cv::cvtColor(img, bgr, cv::COLOR_GRAY2BGR);
  EXPECT_TRUE(SameFeatures(one, orb.Extract(bgr))) << "BGR input is converted to the same grey";
}

TEST(OrbExtractor, EmptyUniformAndTinyImagesGiveNoFeatures) {
  const OrbExtractor orb;
  for (const cv::Mat& img : {cv::Mat(), cv::Mat(480, 640, CV_8U, cv::Scalar(128)),
                             cv::Mat(480, 640, CV_8UC3, cv::Scalar(10, 200, 30)), TexturedImage(30, 30, 1),
                             TexturedImage(38, 200, 2), TexturedImage(1, 1, 3)}) {
    const Features f = orb.Extract(img);
    EXPECT_TRUE(f.keypoints.empty()) << img.size();
    EXPECT_EQ(f.descriptors.rows, 0);
    EXPECT_EQ(f.descriptors.cols, 32);
  }
  // Just above the size limit, only level 0 is used.
  const Features small = orb.Extract(TexturedImage(45, 45, 4));
  EXPECT_FALSE(small.keypoints.empty());
  for (const cv::KeyPoint& k : small.keypoints) EXPECT_EQ(k.octave, 0);
}

TEST(OrbExtractor, RejectsImagesOfOtherTypes) {
  EXPECT_THROW(OrbExtractor().Extract(cv::Mat(100, 100, CV_16U, cv::Scalar(0))), InputError);
  EXPECT_THROW(OrbExtractor().Extract(cv::Mat(100, 100, CV_8UC4, cv::Scalar(0))), InputError);
  EXPECT_THROW(OrbExtractor().Extract(cv::Mat(100, 100, CV_32F, cv::Scalar(0))), InputError);
}

void ExpectOptionError(const OrbOptions& o, const std::string& field, const std::string& value) {
  try {
    OrbExtractor orb(o);
    ADD_FAILURE() << "no error for " << field << " = " << value;
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(field + " = " + value)));
  }
}

TEST(OrbOptions, CheckNamesFieldAndValue) {
  EXPECT_NO_THROW(OrbOptions().Check());
  OrbOptions o;
  o.features = 0;
  ExpectOptionError(o, "features", "0");
  o = {};
  o.levels = 0;
  ExpectOptionError(o, "levels", "0");
  o = {};
  o.scale_factor = 1.0;
  ExpectOptionError(o, "scale_factor", "1");
  o.scale_factor = std::nan("");
  ExpectOptionError(o, "scale_factor", "nan");
  o = {};
  o.ini_fast = 300;
  ExpectOptionError(o, "ini_fast", "300");
  o = {};
  o.min_fast = 25;
  ExpectOptionError(o, "min_fast", "25");
  o = {};
  o.patch_size = 30;
  ExpectOptionError(o, "patch_size", "30");
  o = {};
  o.edge_threshold = 10;
  ExpectOptionError(o, "edge_threshold", "10");
  o = {};
  o.cell = 2;
  ExpectOptionError(o, "cell", "2");
}

// --- matching -------------------------------------------------------------------------------------

// Two views of one larger image: the content moves by `shift` pixels from `previous` to `current`.
struct Pair {
  cv::Mat previous, current;
};
Pair ShiftedPair(const cv::Mat& big, cv::Point shift, cv::Size size) {
  const cv::Point origin(20, 20);
  return {big(cv::Rect(origin, size)).clone(), big(cv::Rect(origin - shift, size)).clone()};
}

cv::Point2f Displacement(const Features& prev, const Features& cur, const cv::DMatch& m) {
  return cur.keypoints[static_cast<size_t>(m.queryIdx)].pt -
         prev.keypoints[static_cast<size_t>(m.trainIdx)].pt;
}

TEST(MatchFeatures, ShiftedImageMatchesWithTheShift) {
  const Pair p = ShiftedPair(TexturedImage(700, 540, 11), cv::Point(7, 3), cv::Size(640, 480));
  const OrbExtractor orb;
  const Features prev = orb.Extract(p.previous), cur = orb.Extract(p.current);
  const std::vector<cv::DMatch> matches = MatchFeatures(prev, cur);
  ASSERT_GT(matches.size(), 400u);
  // A FAST corner on a resampled level can move by a level pixel between the views, so the shift is
  // checked to within one (and two) pixels of the keypoint's own level: 1 px at level 0, 1.2^l px at l.
  int within_one = 0, within_two = 0, gross = 0, level0 = 0, level0_good = 0;
  for (size_t i = 0; i < matches.size(); ++i) {
    const cv::DMatch& m = matches[i];
    if (i > 0) {
      EXPECT_LT(matches[i - 1].queryIdx, m.queryIdx) << "sorted by queryIdx, one per keypoint";
    }
    EXPECT_LE(m.distance, 64.0f);
    const cv::KeyPoint& k = cur.keypoints[static_cast<size_t>(m.queryIdx)];
    const double pixel = std::pow(1.2, k.octave) + 1e-3;
    const cv::Point2f d = Displacement(prev, cur, m) - cv::Point2f(7, 3);
    const double error = std::max(std::abs(d.x), std::abs(d.y));
    within_one += error <= pixel;
    within_two += error <= 2 * pixel;
    gross += error > 10.0;
    if (k.octave == 0) {
      ++level0;
      level0_good += error <= 1.0;
    }
  }
  const double n = static_cast<double>(matches.size());
  EXPECT_GT(within_one, 0.95 * n) << within_one << " of " << n;
  EXPECT_GT(within_two, 0.99 * n) << within_two << " of " << n;
  EXPECT_LT(gross, 0.01 * n) << gross << " of " << n;
  ASSERT_GT(level0, 100);
  EXPECT_GT(level0_good, 0.99 * level0) << level0_good << " of " << level0;
}

TEST(MatchFeatures, RatioAndMutualChecksRejectAmbiguousMatches) {
  // Right: a 37 x 37 textured tile repeated, every keypoint has look-alikes one period away; left:
  // unique texture.
  const cv::Mat tile = TexturedImage(37, 37, 21);
  cv::Mat big;
  cv::repeat(tile, 16, 20, big);
  TexturedImage(340, big.rows, 22).copyTo(big(cv::Rect(0, 0, 340, big.rows)));
  const Pair p = ShiftedPair(big, cv::Point(7, 3), cv::Size(640, 480));
  const OrbExtractor orb;
  const Features prev = orb.Extract(p.previous), cur = orb.Extract(p.current);
  ASSERT_GT(prev.keypoints.size(), 500u);
  auto count_wrong = [&](const std::vector<cv::DMatch>& ms) {
    return std::count_if(ms.begin(), ms.end(), [&](const cv::DMatch& m) {
      const cv::Point2f d = Displacement(prev, cur, m) - cv::Point2f(7, 3);
      return std::hypot(d.x, d.y) > 4.0;
    });
  };
  MatchOptions plain;
  plain.ratio = 1.0;
  plain.mutual = false;
  plain.max_distance = 256;
  const std::vector<cv::DMatch> all = MatchFeatures(prev, cur, plain);
  const std::vector<cv::DMatch> checked = MatchFeatures(prev, cur);
  const auto wrong_all = count_wrong(all), wrong_checked = count_wrong(checked);
  ASSERT_GT(wrong_all, 100) << "the repetitive image must fool a plain nearest neighbour";
  EXPECT_LT(wrong_checked, wrong_all / 5) << wrong_checked << " vs " << wrong_all;
  const double precision_all = 1.0 - static_cast<double>(wrong_all) / static_cast<double>(all.size());
  const double precision_checked =
      checked.empty() ? 1.0 : 1.0 - static_cast<double>(wrong_checked) / static_cast<double>(checked.size());
  EXPECT_GT(precision_checked, precision_all + 0.1) << precision_checked << " vs " << precision_all;
  // Each check alone removes wrong matches.
  MatchOptions ratio_only = plain;
  ratio_only.ratio = 0.8;
  MatchOptions mutual_only = plain;
  mutual_only.mutual = true;
  EXPECT_LT(count_wrong(MatchFeatures(prev, cur, ratio_only)), wrong_all / 2);
  EXPECT_LT(count_wrong(MatchFeatures(prev, cur, mutual_only)), wrong_all);
}

TEST(MatchFeatures, RotatedImageStillMatches) {
  const cv::Mat big = TexturedImage(800, 800, 31);
  const cv::Point2f centre(400, 400);
  const cv::Mat rot = cv::getRotationMatrix2D(centre, 10.0, 1.0);
  cv::Mat rotated;
  cv::warpAffine(big, rotated, rot, big.size(), cv::INTER_LINEAR);
  const cv::Rect view(80, 160, 640, 480);
  const OrbExtractor orb;
  const Features prev = orb.Extract(big(view).clone()), cur = orb.Extract(rotated(view).clone());
  const std::vector<cv::DMatch> matches = MatchFeatures(prev, cur);
  ASSERT_GT(matches.size(), 300u);
  int good = 0;
  for (const cv::DMatch& m : matches) {
    const cv::Point2f p = prev.keypoints[static_cast<size_t>(m.trainIdx)].pt + cv::Point2f(view.tl());
    const cv::Point2f expect(
        static_cast<float>(rot.at<double>(0, 0) * p.x + rot.at<double>(0, 1) * p.y + rot.at<double>(0, 2)),
        static_cast<float>(rot.at<double>(1, 0) * p.x + rot.at<double>(1, 1) * p.y + rot.at<double>(1, 2)));
    const cv::Point2f d = cur.keypoints[static_cast<size_t>(m.queryIdx)].pt + cv::Point2f(view.tl()) - expect;
    if (std::hypot(d.x, d.y) < 3.0) ++good;
  }
  EXPECT_GT(good, 0.9 * static_cast<double>(matches.size())) << good << " of " << matches.size();
}

// The brief's definition, written with OpenCV's brute-force matcher.
std::vector<cv::DMatch> BfMatcherReference(const Features& prev, const Features& cur, const MatchOptions& o) {
  const cv::BFMatcher matcher(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(cur.descriptors, prev.descriptors, knn, 2);
  std::vector<cv::DMatch> backward;
  matcher.match(prev.descriptors, cur.descriptors, backward);
  std::vector<cv::DMatch> out;
  for (const auto& c : knn) {
    if (c.empty() || c[0].distance > static_cast<float>(o.max_distance)) continue;
    if (c.size() > 1 && o.ratio < 1.0 && !(c[0].distance < o.ratio * c[1].distance)) continue;
    if (o.mutual && backward[static_cast<size_t>(c[0].trainIdx)].trainIdx != c[0].queryIdx) continue;
    out.push_back(c[0]);
  }
  return out;
}

TEST(MatchFeatures, SameAsOpenCvBruteForceMatcher) {
  const Pair p = ShiftedPair(TexturedImage(700, 540, 61), cv::Point(7, 3), cv::Size(640, 480));
  const cv::Mat tile = TexturedImage(37, 37, 62);
  cv::Mat repetitive;
  cv::repeat(tile, 14, 18, repetitive);
  const OrbExtractor orb;
  const Features a = orb.Extract(p.previous), b = orb.Extract(p.current), c = orb.Extract(repetitive);
  MatchOptions loose;
  loose.ratio = 0.95;
  loose.max_distance = 100;
  MatchOptions one_way;
  one_way.mutual = false;
  for (const MatchOptions& o : {MatchOptions(), loose, one_way}) {
    for (const auto& [prev, cur] : {std::pair{&a, &b}, std::pair{&b, &c}}) {
      const std::vector<cv::DMatch> ours = MatchFeatures(*prev, *cur, o);
      const std::vector<cv::DMatch> ref = BfMatcherReference(*prev, *cur, o);
      ASSERT_EQ(ours.size(), ref.size());
      for (size_t i = 0; i < ours.size(); ++i) {
        EXPECT_EQ(ours[i].queryIdx, ref[i].queryIdx);
        EXPECT_EQ(ours[i].trainIdx, ref[i].trainIdx);
        EXPECT_EQ(ours[i].distance, ref[i].distance);
      }
    }
  }
}

// Random descriptors drawn from a small pool (many equal distances, so that every tie rule is exercised),
// `n` rows.
Features PooledDescriptors(int n, int pool, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat bank(pool, 32, CV_8U);
  rng.fill(bank, cv::RNG::UNIFORM, 0, 256);
  Features f;
  f.descriptors.create(n, 32, CV_8U);
  for (int i = 0; i < n; ++i) {
    bank.row(rng.uniform(0, pool)).copyTo(f.descriptors.row(i));
    if (rng.uniform(0, 3) == 0) f.descriptors.at<uchar>(i, rng.uniform(0, 32)) ^= static_cast<uchar>(1 << rng.uniform(0, 8));
    f.keypoints.emplace_back(cv::Point2f(static_cast<float>(i), 0.0f), 31.0f);
  }
  return f;
}

TEST(MatchFeatures, AvxKernelGivesTheScalarKernelsMatches) {
  if (!MatchKernelAvailable(MatchKernel::kAvx512)) GTEST_SKIP() << "this CPU has no AVX-512 VPOPCNTQ";
  MatchOptions everything;  // every row's best neighbour and distance
  everything.ratio = 1.0;
  everything.max_distance = 256;
  everything.mutual = false;
  MatchOptions ratio_only = everything;  // the second best decides
  ratio_only.ratio = 0.9;
  MatchOptions mutual_only = everything;  // the backward scan decides
  mutual_only.mutual = true;
  // Sizes around the 8-row blocks (1, 7, 8, 9, ...), and a full frame.
  for (const auto& [n_prev, n_cur] :
       {std::pair{1, 1}, {1, 5}, {7, 3}, {8, 8}, {9, 17}, {15, 16}, {16, 15}, {33, 40}, {1000, 1000}}) {
    for (int pool : {3, 50}) {
      const Features prev = PooledDescriptors(n_prev, pool, static_cast<unsigned>(n_prev * 31 + pool));
      const Features cur = PooledDescriptors(n_cur, pool, static_cast<unsigned>(n_cur * 17 + pool + 1));
      for (const MatchOptions& o : {MatchOptions(), everything, ratio_only, mutual_only}) {
        const std::vector<cv::DMatch> scalar = MatchFeatures(prev, cur, o, MatchKernel::kScalar);
        const std::vector<cv::DMatch> avx = MatchFeatures(prev, cur, o, MatchKernel::kAvx512);
        ASSERT_EQ(avx.size(), scalar.size()) << n_prev << " x " << n_cur << ", pool " << pool;
        for (size_t i = 0; i < avx.size(); ++i) {
          EXPECT_EQ(avx[i].queryIdx, scalar[i].queryIdx);
          EXPECT_EQ(avx[i].trainIdx, scalar[i].trainIdx);
          EXPECT_EQ(avx[i].distance, scalar[i].distance);
        }
      }
      if (n_prev > 1) {
        EXPECT_EQ(MatchFeatures(prev, cur, everything, MatchKernel::kAvx512).size(), static_cast<size_t>(n_cur));
      }
    }
  }
}

TEST(MatchFeatures, EmptyInputsGiveNoMatches) {
  const Features f = OrbExtractor().Extract(Image640());
  const Features empty;
  EXPECT_TRUE(MatchFeatures(empty, f).empty());
  EXPECT_TRUE(MatchFeatures(f, empty).empty());
  EXPECT_TRUE(MatchFeatures(empty, empty).empty());
  EXPECT_TRUE(MatchFeatures(OrbExtractor().Extract(cv::Mat()), f).empty());
}

TEST(MatchFeatures, DeterministicAndSelfMatchIsIdentity) {
  const Features f = OrbExtractor().Extract(Image640(41));
  const std::vector<cv::DMatch> a = MatchFeatures(f, f), b = MatchFeatures(f, f);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].queryIdx, b[i].queryIdx);
    EXPECT_EQ(a[i].trainIdx, b[i].trainIdx);
    EXPECT_EQ(a[i].queryIdx, a[i].trainIdx);
    EXPECT_EQ(a[i].distance, 0.0f);
  }
  EXPECT_GT(a.size(), 0.9 * static_cast<double>(f.keypoints.size()));
}

TEST(MatchFeatures, DistanceLimitAndBadDescriptors) {
  const Pair p = ShiftedPair(TexturedImage(700, 540, 51), cv::Point(7, 3), cv::Size(640, 480));
  const OrbExtractor orb;
  const Features prev = orb.Extract(p.previous), cur = orb.Extract(p.current);
  MatchOptions strict;
  strict.max_distance = 10;
  for (const cv::DMatch& m : MatchFeatures(prev, cur, strict)) EXPECT_LE(m.distance, 10.0f);
  EXPECT_LT(MatchFeatures(prev, cur, strict).size(), MatchFeatures(prev, cur).size());
  Features broken = cur;
  broken.descriptors = cv::Mat(static_cast<int>(cur.keypoints.size()), 16, CV_8U, cv::Scalar(0));
  EXPECT_THROW(MatchFeatures(prev, broken), InputError);
  broken.descriptors = cur.descriptors.rowRange(0, 3);
  EXPECT_THROW(MatchFeatures(broken, cur), InputError);
}

TEST(MatchOptions, CheckNamesFieldAndValue) {
  EXPECT_NO_THROW(MatchOptions().Check());
  MatchOptions o;
  o.ratio = 1.5;
  EXPECT_THAT([&] { o.Check(); }, ::testing::ThrowsMessage<InputError>(HasSubstr("ratio = 1.5")));
  o = {};
  o.ratio = 0.0;
  EXPECT_THAT([&] { o.Check(); }, ::testing::ThrowsMessage<InputError>(HasSubstr("ratio = 0")));
  o = {};
  o.max_distance = -1;
  EXPECT_THAT([&] { o.Check(); }, ::testing::ThrowsMessage<InputError>(HasSubstr("max_distance = -1")));
  const Features f;
  EXPECT_THROW(MatchFeatures(f, f, o), InputError);
}

}  // namespace
}  // namespace doe::filter
