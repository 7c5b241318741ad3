// `doe run`: one command from a scene file to the summary tables and the self-contained report, and
// the validation gates on short walking and sitting scenes (60 frames at 320x240) that catch
// regressions of filter and tracker. The full-length runs are behind the ctest label "long".
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/core/test_util.h"
#include "tests/tools/cli_runner.h"

namespace doe {
namespace {

using ::testing::HasSubstr;
using testing::RunDoe;
using testing::Slurp;

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// doe run of a scene, once per process and scene.
struct RunOutput {
  std::filesystem::path path;
  testing::RunResult result;
  RunOutput(const std::string& scene, int frames) {
    path = std::filesystem::temp_directory_path() / ("doe_run_cli_" + scene + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path);
    result = RunDoe({"run", std::string(DOE_SOURCE_DIR) + "/scenes/" + scene + ".yaml", "-o", path.string(),
                     "--frames", std::to_string(frames), "--size", "320x240", "--overlays", "20", "-q"});
  }
  ~RunOutput() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  nlohmann::json Summary() const { return nlohmann::json::parse(Slurp(path / "summary.json")); }
};

const RunOutput& Walking() {
  static const RunOutput run("walking_xyz", 60);
  return run;
}
const RunOutput& Sitting() {
  static const RunOutput run("sitting_xyz", 60);
  return run;
}

TEST(RunCli, WritesSummaryTablesAndAllVariants) {
  const RunOutput& run = Walking();
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  const nlohmann::json s = run.Summary();
  EXPECT_EQ(s["rendered"], true);
  EXPECT_EQ(s["frames"], 60);
  for (const char* v : {"none", "semantic", "geometric", "doe", "oracle"}) {
    ASSERT_TRUE(s["variants"].contains(v)) << v;
    const auto& m = s["variants"][v];
    for (const char* key : {"ate", "rpe", "filter", "frames_tracked", "ms_per_frame", "ate_improvement_percent"})
      EXPECT_TRUE(m.contains(key)) << v << " " << key;
    EXPECT_TRUE(std::filesystem::exists(run.path / v / "trajectory.txt")) << v;
  }
  EXPECT_DOUBLE_EQ(s["variants"]["none"]["ate_improvement_percent"].get<double>(), 0.0);
  // The improvement is computed from the ATEs it sits beside.
  const double none = s["variants"]["none"]["ate"]["rmse"], doe = s["variants"]["doe"]["ate"]["rmse"];
  EXPECT_NEAR(s["variants"]["doe"]["ate_improvement_percent"].get<double>(), 100 * (none - doe) / none, 1e-9);
  EXPECT_TRUE(std::filesystem::exists(run.path / "dataset" / "rgb.txt"));
  const std::string md = Slurp(run.path / "summary.md");
  EXPECT_THAT(md, HasSubstr("| variant | ATE RMSE (m) | ATE impr."));
  EXPECT_THAT(md, HasSubstr("| variant | precision | recall | F1 | static kept |"));
  EXPECT_THAT(run.result.out, HasSubstr("| doe |"));
  EXPECT_THAT(run.result.out, HasSubstr("report.html"));
}

// The dynamic share is the dataset's: every variant's metrics.json has the same, summary.json and
// summary.md show it once, its pixel share is the one the renderer wrote into manifest.json.
TEST(RunCli, DynamicShareOnceForTheDataset) {
  const RunOutput& run = Walking();
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  const nlohmann::json s = run.Summary();
  ASSERT_TRUE(s.contains("dynamic_share"));
  const nlohmann::json& d = s["dynamic_share"];
  EXPECT_EQ(d["pixels"]["frames"], 60);
  EXPECT_EQ(d["keypoints"]["frames"], 60);
  EXPECT_GT(d["keypoints"]["mean"].get<double>(), 0.0);
  EXPECT_LE(d["keypoints"]["mean"].get<double>(), d["keypoints"]["max"].get<double>());
  for (const char* v : {"none", "semantic", "geometric", "doe", "oracle"}) {
    EXPECT_EQ(s["variants"][v]["dynamic_share"], d) << v;
    EXPECT_EQ(nlohmann::json::parse(Slurp(run.path / v / "metrics.json"))["dynamic_share"], d) << v;
  }
  const nlohmann::json manifest = nlohmann::json::parse(Slurp(run.path / "dataset" / "manifest.json"));
  EXPECT_EQ(manifest["dynamic_share"]["pixels"], d["pixels"]) << "renderer and pipeline count the same masks";
  const std::string md = Slurp(run.path / "summary.md");
  EXPECT_EQ(Count(md, "| share per frame | mean | median | p90 | max | frames >= 30 % |"), 1u);
  char row[128];
  std::snprintf(row, sizeof(row), "| keypoints on moving pixels | %.1f %% |", 100 * d["keypoints"]["mean"].get<double>());
  EXPECT_THAT(md, HasSubstr(row));
  EXPECT_THAT(md, HasSubstr(" | " + std::to_string(d["keypoints"]["frames_at_least_30"].get<long>()) + " / 60 |"));
  EXPECT_THAT(run.result.out, HasSubstr("| moving pixels |"));
}

TEST(RunCli, ReportIsSelfContainedWithPlotsAndOverlays) {
  const RunOutput& run = Walking();
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  const std::string html = Slurp(run.path / "report.html");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_THAT(html, HasSubstr("</html>"));
  for (const char* id : {"table-dynamic-share", "table-trajectory", "table-filter", "trajectories", "ate-over-time",
                         "dynamic-share-over-time", "precision-recall", "counts", "overlays"})
    EXPECT_THAT(html, HasSubstr(std::string("id=\"") + id + "\"")) << id;
  // Nothing is fetched: no scripts, stylesheets or images by URL (the SVG namespace is not a fetch).
  for (const char* fetch : {"src=\"http", "href=\"http", "src=\"//", "href=\"//", "url("})
    EXPECT_EQ(html.find(fetch), std::string::npos) << fetch;
  EXPECT_EQ(html.find("<script"), std::string::npos);
  // Six plots; the trajectory plot has the ground truth and one line per variant; the dynamic share
  // over time sits beside ATE over time.
  EXPECT_EQ(Count(html, "<svg "), 6);
  const size_t ate_plot = html.find("id=\"ate-over-time\""), share_plot = html.find("id=\"dynamic-share-over-time\"");
  EXPECT_LT(html.rfind("<div class=\"side-by-side\">", ate_plot), ate_plot);
  EXPECT_EQ(html.rfind("<div class=\"side-by-side\">", share_plot), html.rfind("<div class=\"side-by-side\">", ate_plot));
  for (const char* label : {"ground truth", "none", "semantic", "geometric", "doe", "oracle", "moving pixels",
                            "moving keypoints"})
    EXPECT_THAT(html, HasSubstr(std::string("class=\"series\" data-label=\"") + label + "\"")) << label;
  // Precision/recall bars carry the values of summary.json.
  const nlohmann::json s = run.Summary();
  char recall[64];
  std::snprintf(recall, sizeof(recall), "data-group=\"doe\" data-metric=\"recall\" data-value=\"%g\"",
                s["variants"]["doe"]["filter"]["recall"].get<double>());
  EXPECT_THAT(html, HasSubstr(recall));
  // Overlays embedded as images, for the variants that remove features.
  // (libstdc++'s std::regex recurses per character: no regex over the megabytes of base64.)
  EXPECT_GE(Count(html, "<img class=\"overlay\""), 4);
  EXPECT_EQ(Count(html, "<img class=\"overlay\""), Count(html, "src=\"data:image/jpeg;base64,"));
}

// Every regular file under `root`, by its path relative to it.
std::map<std::string, std::filesystem::path> FilesUnder(const std::filesystem::path& root) {
  std::map<std::string, std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.is_regular_file()) files[e.path().lexically_relative(root).string()] = e.path();
  return files;
}

// metrics.json without what names the dataset's place or times the run.
nlohmann::json WithoutPlacesAndTimes(nlohmann::json m) {
  for (const char* key : {"dataset", "camera", "detections", "ms_per_frame"}) m.erase(key);
  return m;
}

// `doe run SCENE` renders and tracks in one pass, the frames going from the renderer to the variants
// in memory: its dataset is the one `doe render` writes, byte for byte, and every variant's output is
// that of `doe run` over that written dataset (which reads the images back from the files); with
// --no-dataset, the same results and no dataset.
TEST(RunCli, OnePassGivesTheDatasetAndResultsOfRenderThenRun) {
  const RunOutput& run = Walking();
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  testing::TempDir dir;
  const std::string scene = std::string(DOE_SOURCE_DIR) + "/scenes/walking_xyz.yaml";
  const auto rendered = dir.path() / "rendered", tracked = dir.path() / "tracked", bare = dir.path() / "bare";
  auto r = RunDoe({"render", scene, "-o", rendered.string(), "--frames", "60", "--size", "320x240", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto dataset_files = FilesUnder(rendered);
  ASSERT_EQ(FilesUnder(run.path / "dataset").size(), dataset_files.size());
  for (const auto& [name, path] : dataset_files) EXPECT_EQ(Slurp(run.path / "dataset" / name), Slurp(path)) << name;

  r = RunDoe({"run", rendered.string(), "-o", tracked.string(), "--overlays", "20", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunDoe({"run", scene, "-o", bare.string(), "--frames", "60", "--size", "320x240", "--overlays", "20",
              "--no-dataset", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(bare / "dataset"));
  EXPECT_TRUE(nlohmann::json::parse(Slurp(bare / "summary.json"))["dataset"].is_null());
  for (const char* v : {"none", "semantic", "geometric", "doe", "oracle"}) {
    const auto files = FilesUnder(tracked / v);
    EXPECT_GE(files.size(), 4u) << v;
    for (const auto* other : {&run.path, &bare}) {
      ASSERT_EQ(FilesUnder(*other / v).size(), files.size()) << v;
      for (const auto& [name, path] : files) {
        if (name == "metrics.json")
          EXPECT_EQ(WithoutPlacesAndTimes(nlohmann::json::parse(Slurp(*other / v / name))),
                    WithoutPlacesAndTimes(nlohmann::json::parse(Slurp(path))))
              << v << "/" << name;
        else
          EXPECT_EQ(Slurp(*other / v / name), Slurp(path)) << v << "/" << name;
      }
    }
  }
}

// Regression gates, set below what the current code measures (in parentheses, 60 frames at 320x240):
// they fail when a change makes filter or tracker clearly worse.
TEST(RunValidation, WalkingGates) {
  const RunOutput& run = Walking();
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  const auto v = run.Summary()["variants"];
  EXPECT_EQ(v["oracle"]["filter"]["precision"], 1.0);
  EXPECT_EQ(v["oracle"]["filter"]["recall"], 1.0);
  EXPECT_GT(v["doe"]["filter"]["recall"].get<double>(), 0.6);
  EXPECT_GT(v["doe"]["filter"]["recall"].get<double>(), v["geometric"]["filter"]["recall"].get<double>() + 0.2);
  EXPECT_GT(v["doe"]["filter"]["precision"].get<double>(), 0.12);
  EXPECT_GT(v["doe"]["filter"]["static_in_box_kept"].get<double>(), 0.15);
  for (const char* name : {"none", "semantic", "geometric", "doe", "oracle"}) {
    EXPECT_EQ(v[name]["frames_tracked"], 60) << name;
    EXPECT_LT(v[name]["ate"]["rmse"].get<double>(), 0.015) << name;
  }
  EXPECT_LT(v["doe"]["ate"]["rmse"].get<double>(), 2.0 * v["oracle"]["ate"]["rmse"].get<double>());
}

TEST(RunValidation, SittingGates) {
  const RunOutput& run = Sitting();
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  const auto v = run.Summary()["variants"];
  EXPECT_EQ(v["oracle"]["filter"]["precision"], 1.0);
  // DOE's point on sitting people: it gives back static features that the boxes would throw away.
  EXPECT_GT(v["doe"]["filter"]["static_in_box_kept"].get<double>(), 0.3);
  EXPECT_EQ(v["semantic"]["filter"]["static_in_box_kept"], 0.0);
  EXPECT_GT(v["doe"]["filter"]["static_kept"].get<double>(), v["semantic"]["filter"]["static_kept"].get<double>());
  for (const char* name : {"none", "semantic", "geometric", "doe", "oracle"}) {
    EXPECT_EQ(v[name]["frames_tracked"], 60) << name;
    EXPECT_LT(v[name]["ate"]["rmse"].get<double>(), 0.015) << name;
  }
}

class RunCliBadInput : public ::testing::Test {
 protected:
  testing::TempDir dir;
  std::filesystem::path Out() const { return dir.path() / "out"; }
};

TEST_F(RunCliBadInput, UnknownVariantMissingInputAndSceneFlagsOnADataset) {
  const std::string scene = std::string(DOE_SOURCE_DIR) + "/scenes/walking_xyz.yaml";
  auto r = RunDoe({"run", scene, "-o", Out().string(), "--variants", "none,magic", "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("unknown variant 'magic'"));
  r = RunDoe({"run", (dir.path() / "nothing.yaml").string(), "-o", Out().string(), "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("neither a scene file nor a dataset folder"));
  r = RunDoe({"run", dir.path().string(), "-o", Out().string(), "--seed", "3", "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("apply to scene files"));
  EXPECT_FALSE(std::filesystem::exists(Out()));
}

}  // namespace
}  // namespace doe
