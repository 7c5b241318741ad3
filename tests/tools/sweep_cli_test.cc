// `doe sweep`: jobs in parallel, aggregation across seeds, resuming (finished jobs with unchanged
// inputs are skipped, changed ones rerun), an interrupted sweep that resumes cleanly, the lock
// against a second sweep on the same folder, and manifest errors with file and line.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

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

void Write(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

size_t Lines(const std::string& text) { return static_cast<size_t>(std::count(text.begin(), text.end(), '\n')); }

class SweepCli : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* scene : {"walking_xyz", "office_xyz"})
      std::filesystem::copy_file(std::string(DOE_SOURCE_DIR) + "/scenes/" + scene + ".yaml",
                                 dir.path() / (std::string(scene) + ".yaml"));
    Write(Manifest(), "scenes: [walking_xyz.yaml, office_xyz.yaml]\nvariants: [none, doe, oracle]\nseeds: [1, 2]\n"
                      "frames: 12\nsize: 160x120\nworkers: 2\n");
  }
  std::filesystem::path Manifest() const { return dir.path() / "m.yaml"; }
  std::filesystem::path Out() const { return dir.path() / "out"; }
  testing::TempDir dir;
};

TEST_F(SweepCli, RunsAggregatesAndResumes) {
  auto r = RunDoe({"sweep", Manifest().string(), "-o", Out().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("4 jobs (2 scenes x 1 option sets x 2 seeds, 3 variants each): 0 already finished"));
  const std::string csv = Slurp(Out() / "sweep.csv");
  EXPECT_EQ(Lines(csv), 1u + 2u * 3u);  // header + scenes x variants
  EXPECT_THAT(csv, HasSubstr("walking_xyz,default,oracle,2,"));
  EXPECT_THAT(Slurp(Out() / "sweep.md"), HasSubstr("| walking_xyz | doe |"));
  for (const char* id : {"walking_xyz__default__s1", "walking_xyz__default__s2", "office_xyz__default__s1"}) {
    EXPECT_TRUE(std::filesystem::exists(Out() / "jobs" / id / "summary.json")) << id;
    EXPECT_TRUE(std::filesystem::exists(Out() / "jobs" / (std::string(id) + ".done"))) << id;
    EXPECT_FALSE(std::filesystem::exists(Out() / "jobs" / id / "dataset")) << id << ": datasets are not kept by default";
  }
  // Seeds change the people and the detector's errors: the spread of doe's recall across them is not zero.
  const size_t row = csv.find("walking_xyz,default,doe,2,");
  ASSERT_NE(row, std::string::npos);
  std::vector<std::string> cells;
  std::stringstream line(csv.substr(row, csv.find('\n', row) - row));
  for (std::string cell; std::getline(line, cell, ',');) cells.push_back(cell);
  ASSERT_EQ(cells.size(), 4u + 2u * 18u);
  EXPECT_GT(std::stod(cells[13]), 0.0);  // recall_std
  EXPECT_GT(std::stod(cells[12]), 0.3);  // recall_mean
  // The dynamic share per scene: the mean over seeds of the jobs' own metrics.json, the same for every
  // variant (it is the dataset's); the office without people has none.
  const auto column = [&](const std::string& name) {
    const std::string header = csv.substr(0, csv.find('\n'));
    std::stringstream ss(header);
    size_t i = 0;
    for (std::string h; std::getline(ss, h, ','); ++i)
      if (h == name) return i;
    ADD_FAILURE() << "no column " << name;
    return size_t{0};
  };
  double seeds_mean = 0;
  for (const char* id : {"walking_xyz__default__s1", "walking_xyz__default__s2"})
    seeds_mean += nlohmann::json::parse(Slurp(Out() / "jobs" / id / "doe" / "metrics.json"))["dynamic_share"]
                      ["keypoints"]["mean"].get<double>() / 2;
  EXPECT_GT(seeds_mean, 0.0);
  EXPECT_NEAR(std::stod(cells[column("keypoint_share_mean_mean")]), seeds_mean, 1e-5 * seeds_mean);  // %.6g
  bool found = false;
  for (const auto& json_row : nlohmann::json::parse(Slurp(Out() / "sweep.json")))
    if (json_row["scene"] == "walking_xyz" && json_row["variant"] == "doe") {
      found = true;
      EXPECT_NEAR(json_row["keypoint_share_mean"]["mean"].get<double>(), seeds_mean, 1e-15);
      EXPECT_EQ(json_row["keypoint_share_mean"]["n"], 2);
    }
  EXPECT_TRUE(found);
  for (const char* metric : {"keypoint_share_p90_mean", "keypoint_share_max_mean", "keypoint_frames_at_least_30_mean",
                             "keypoint_share_frames_mean", "pixel_share_mean_mean"})
    EXPECT_LT(column(metric), cells.size()) << metric;
  EXPECT_EQ(cells[column("keypoint_share_frames_mean")], "12");
  const std::string oracle_row = csv.substr(csv.find("walking_xyz,default,oracle,2,"));
  EXPECT_THAT(oracle_row, HasSubstr(cells[column("keypoint_share_mean_mean")] + "," +
                                    cells[column("keypoint_share_mean_std")] + ","));
  std::stringstream office(csv.substr(csv.find("office_xyz,default,doe,2,")));
  std::vector<std::string> office_cells;
  for (std::string cell; office_cells.size() < cells.size() && std::getline(office, cell, ',');) office_cells.push_back(cell);
  EXPECT_EQ(office_cells[column("keypoint_share_max_mean")], "0");
  const std::string md = Slurp(Out() / "sweep.md");
  EXPECT_THAT(md, HasSubstr("## dynamic share"));
  EXPECT_THAT(md, HasSubstr("| office_xyz | default | 0.0 % | 0.0 % | 0.0 % | 0.0 / 12 |"));

  // Nothing changed: every job is skipped and the tables come out the same.
  r = RunDoe({"sweep", Manifest().string(), "-o", Out().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("4 already finished, 0 to run"));
  EXPECT_EQ(Slurp(Out() / "sweep.csv"), csv);

  // One scene file changed: its two jobs run again.
  std::ofstream(dir.path() / "office_xyz.yaml", std::ios::app) << "# edited\n";
  r = RunDoe({"sweep", Manifest().string(), "-o", Out().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("2 already finished, 2 to run"));
}

// keep_datasets: true keeps each job's rendered dataset, and the job's results do not change with it.
TEST_F(SweepCli, KeepsDatasetsWhenAsked) {
  Write(Manifest(), "scenes: [walking_xyz.yaml]\nvariants: [doe]\nframes: 8\nsize: 160x120\n");
  auto r = RunDoe({"sweep", Manifest().string(), "-o", Out().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto job = Out() / "jobs" / "walking_xyz__default__s1";
  EXPECT_FALSE(std::filesystem::exists(job / "dataset"));
  const std::string trajectory = Slurp(job / "doe" / "trajectory.txt");
  EXPECT_FALSE(trajectory.empty());
  Write(Manifest(), "scenes: [walking_xyz.yaml]\nvariants: [doe]\nframes: 8\nsize: 160x120\nkeep_datasets: true\n");
  r = RunDoe({"sweep", Manifest().string(), "-o", Out().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("0 already finished, 1 to run"));  // the job's arguments changed
  EXPECT_TRUE(std::filesystem::exists(job / "dataset" / "rgb.txt"));
  EXPECT_EQ(Slurp(job / "doe" / "trajectory.txt"), trajectory);
}

TEST_F(SweepCli, InterruptedSweepLeavesNoFinishedLookingJobAndResumes) {
  // SIGINT after 2 s: the jobs running then are stopped and cleaned up, no tables are written.
  auto r = testing::RunDoeInterrupted({"sweep", Manifest().string(), "-o", Out().string(), "--workers", "1"}, 2.0, "INT");
  ASSERT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("sweep interrupted"));
  EXPECT_FALSE(std::filesystem::exists(Out() / "sweep.csv"));
  int done = 0;
  for (const auto& e : std::filesystem::directory_iterator(Out() / "jobs")) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".partial-"), std::string::npos) << name;  // no half-written run left behind
    if (e.path().extension() == ".done") {
      ++done;
      EXPECT_TRUE(std::filesystem::exists(Out() / "jobs" / e.path().stem() / "summary.json")) << name;
    }
  }
  EXPECT_LT(done, 4);
  r = RunDoe({"sweep", Manifest().string(), "-o", Out().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr(std::to_string(done) + " already finished, " + std::to_string(4 - done) + " to run"));
  EXPECT_EQ(Lines(Slurp(Out() / "sweep.csv")), 7u);
}

TEST_F(SweepCli, OutputFolderInUseByAnotherSweep) {
  std::filesystem::create_directories(Out());
  const int fd = ::open((Out() / ".sweep.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const auto r = RunDoe({"sweep", Manifest().string(), "-o", Out().string()});
  ::close(fd);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("is in use by another sweep"));
}

TEST_F(SweepCli, ManifestErrorsNameFileAndLine) {
  Write(Manifest(), "scenes: [walking_xyz.yaml]\nvariants: [none, magic]\n");
  auto r = RunDoe({"sweep", Manifest().string(), "-o", Out().string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("m.yaml:2:"));
  EXPECT_THAT(r.err, HasSubstr("unknown variant 'magic'"));
  Write(Manifest(), "scenes: [walking_xyz.yaml, nowhere.yaml]\n");
  r = RunDoe({"sweep", Manifest().string(), "-o", Out().string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("m.yaml:1:"));
  EXPECT_THAT(r.err, HasSubstr("unknown scene: no file"));
  Write(Manifest(), "scenes: [walking_xyz.yaml]\nseed: [1]\n");
  r = RunDoe({"sweep", Manifest().string(), "-o", Out().string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("unknown key 'seed' (did you mean 'seeds'?)"));
  // Found by tests/fuzz (sweep_manifest): a scene listed twice gave two jobs with one id and folder.
  std::filesystem::create_directory(dir.path() / "sub");
  std::filesystem::copy_file(dir.path() / "office_xyz.yaml", dir.path() / "sub" / "office_xyz.yaml");
  Write(Manifest(), "scenes: [office_xyz.yaml, walking_xyz.yaml,\n         sub/office_xyz.yaml]\n");
  r = RunDoe({"sweep", Manifest().string(), "-o", Out().string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("m.yaml:2:10: scenes: a scene named 'office_xyz' is listed twice"));
  Write(Manifest(), "scenes: {a: b}\n");  // YAML::InvalidNode escaped (tests/fuzz)
  r = RunDoe({"sweep", Manifest().string(), "-o", Out().string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("m.yaml:1:9: scenes: expected a non-empty list"));
  EXPECT_FALSE(std::filesystem::exists(Out() / "jobs"));
}

}  // namespace
}  // namespace doe
