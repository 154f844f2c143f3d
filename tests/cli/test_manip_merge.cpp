// Shards (issue 19): manip-track --shard K/N (flag path and --task) and manip-compare --shard, merged by
// manip-merge into the file the whole batch writes on one machine (every dataset but the wall-clock
// diagnostics/step_time, read through the formats reader); the sweeps of scripts/sweep/ through GNU
// parallel and a one-node Slurm on this host (skipped, with the reason, when its daemons do not come up);
// and each refusal of --shard and manip-merge: exit code 2, one line naming the files, nothing left behind.

#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "manip/formats/trajectory_file.hpp"

namespace {

using manip::formats::read_trajectory;
using manip::formats::Trajectory;
using manip::testing::read_text;

// A command without its trailing "-o FILE" (a run's command names the file it was written to).
std::string without_output(const std::string& command) { return command.substr(0, command.rfind(" -o ")); }

// The merged file against the single run: metadata but the command, and every run's channels,
// diagnostics (but step_time) and command (but its output), exactly.
void expect_same_batch(const Trajectory& merged, const Trajectory& one) {
  EXPECT_FALSE(merged.shard);
  auto meta = merged.meta, one_meta = one.meta;
  meta.command = one_meta.command = "";
  EXPECT_EQ(meta, one_meta);
  ASSERT_EQ(merged.runs.size(), one.runs.size());
  for (std::size_t i = 0; i < one.runs.size(); ++i) {
    SCOPED_TRACE("run " + std::to_string(i));
    const auto& a = merged.runs[i];
    const auto& b = one.runs[i];
    EXPECT_EQ(without_output(a.meta.command), without_output(b.meta.command));
    EXPECT_EQ(a.t, b.t);
    EXPECT_EQ(a.q, b.q);
    EXPECT_EQ(a.x, b.x);
    ASSERT_EQ(a.M.has_value(), b.M.has_value());
    if (a.M) {
      EXPECT_EQ(*a.M, *b.M);
    }
    EXPECT_EQ(a.M_target.has_value(), b.M_target.has_value());
    if (a.M_target) {
      EXPECT_EQ(*a.M_target, *b.M_target);
    }
    EXPECT_EQ(a.tasks, b.tasks);
    auto da = a.diagnostics, db = b.diagnostics;
    da.erase("step_time");
    db.erase("step_time");
    EXPECT_EQ(da, db);
  }
}

class ManipMerge : public manip::testing::CliTest {
 protected:
  // Seven initial configurations of the 4-DoF planar arm, a fixed ellipsoid as main task.
  const std::string batch =
      "--robot 'planar:n=4;length=4' --target-q 1.2,-0.8,0.9,0.4 --steps 20 --gain-M 3 --q0 0.1,0.2,0.3,0.4 "
      "--q0 0.5,0.1,-0.3,0.2 --q0 -0.4,0.9,0.2,0.1 --q0 1,1,1,1 --q0 0.2,-0.2,0.6,-0.6 --q0 0.3,0.3,0.3,0.3 "
      "--q0 -1,0.5,0.5,0.5 --quiet";

  void expect_ok(const std::string& tool, const std::string& args) const {
    const auto r = run(tool, args);
    ASSERT_EQ(r.code, 0) << tool << " " << args << "\n" << r.err;
  }

  // Runs `command` in a shell in work() with MANIP_BIN set to the built tools; its exit code, and its
  // stdout and stderr together.
  manip::testing::ToolResult shell(const std::string& command) const {
    const std::string log = work("shell.log").string();
    const int status = std::system(("cd '" + work().string() + "' && MANIP_BIN='" + MANIP_TOOLS_DIR + "' " +
                                    command + " >'" + log + "' 2>&1 </dev/null")
                                       .c_str());
    const std::string text = read_text(log);
    std::filesystem::remove(log);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text, ""};
  }

  // manip-merge refusing `args` with a message containing `message`.
  void expect_refused(const std::string& args, const std::string& message) const {
    const auto r = refused("manip-merge", args);
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  }
};

TEST_F(ManipMerge, ShardsOfTheFlagPathMergeIntoTheSingleRun) {
  expect_ok("manip-track", batch + " -o all.h5");
  for (const char* k : {"1", "2", "3"})
    expect_ok("manip-track", batch + " --shard " + k + "/3 -o shard-" + k + ".h5");
  const Trajectory second = read_trajectory(work("shard-2.h5"));
  ASSERT_TRUE(second.shard);
  EXPECT_EQ(second.shard->cases, 7u);
  EXPECT_EQ(second.runs.size(), 2u);                                               // blocks of 3, 2, 2
  EXPECT_NE(second.runs[0].meta.command.find("--q0 1,1,1,1"), std::string::npos);  // case 3
  // Any order of the inputs.
  expect_ok("manip-merge", "shard-3.h5 shard-1.h5 shard-2.h5 -o merged.h5");
  expect_same_batch(read_trajectory(work("merged.h5")), read_trajectory(work("all.h5")));
}

// Format version 2 (stacked runs): shards written as version 2, one of them compressed, merge into the
// version 2 file of the single run; each run's label and resolved settings as well as every channel; a
// version 1 single run reads alike.
TEST_F(ManipMerge, Version2ShardsMergeIntoTheSingleRun) {
  expect_ok("manip-track", batch + " --file-version 2 -o all.h5");
  expect_ok("manip-track", batch + " -o all-v1.h5");
  expect_ok("manip-track", batch + " --shard 1/3 --compress -o shard-1.h5");
  for (const char* k : {"2", "3"})
    expect_ok("manip-track", batch + " --shard " + k + "/3 --file-version 2 -o shard-" + k + ".h5");
  expect_ok("manip-merge", "shard-3.h5 shard-1.h5 shard-2.h5 -o merged.h5");
  const Trajectory merged = read_trajectory(work("merged.h5")), one = read_trajectory(work("all.h5"));
  EXPECT_EQ(read_trajectory(work("shard-1.h5")).version, 2);
  EXPECT_EQ(merged.version, 2);
  EXPECT_EQ(one.version, 2);
  expect_same_batch(merged, one);
  expect_same_batch(read_trajectory(work("all-v1.h5")), one);
  for (std::size_t i = 0; i < one.runs.size(); ++i) {
    EXPECT_EQ(merged.runs[i].meta.label, "case " + std::to_string(i));
    EXPECT_EQ(merged.runs[i].meta.settings, one.runs[i].meta.settings);
    EXPECT_EQ(nlohmann::json::parse(merged.runs[i].meta.settings)["steps"], 20);
  }
  const auto refused = run("manip-track", batch + " --compress --file-version 1 -o x.h5");
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("--compress needs --file-version 2"), std::string::npos) << refused.err;
}

TEST_F(ManipMerge, ShardsOfATaskFileMergeIntoTheSingleRun) {
  write("task.json",
        R"({"format": "manip-task", "version": 1, "robot": "planar:n=3;length=1",
    "q0": [[0.1, 0.2, 0.3], [0.4, 0.5, 0.6], [0.7, -0.2, 0.1], [0.0, 1.0, 0.5]],
    "simulation": {"dt": 0.01, "steps": 15},
    "tasks": [{"name": "tip", "type": "position", "link": "ee", "rows": [0, 1], "hold": true},
              {"name": "M", "type": "manipulability", "links": ["ee"], "rows": [0, 1], "priority": 1,
               "target": [[0.5, 0.1], [0.1, 0.3]]}]})");
  expect_ok("manip-track", "--task task.json -o all.h5 --quiet");
  expect_ok("manip-track", "--task task.json --shard 1/2 -o a.h5 --quiet");
  expect_ok("manip-track", "--task task.json --shard 2/2 -o b.h5 --quiet");
  expect_ok("manip-merge", "a.h5 b.h5 -o merged.h5");
  expect_same_batch(read_trajectory(work("merged.h5")), read_trajectory(work("all.h5")));
}

TEST_F(ManipMerge, ShardsOfManipCompareMergeIntoItsTrajectoriesAndTable) {
  const std::string task =
      "--controllers geometric,euclidean --robot 'planar:n=3;length=5' --target-M '20,0;0,5' --steps 10 "
      "--q0 0.3,0.5,0.4 --q0 0.6,-0.2,0.9 --q0 1,0.2,-0.4 --format json --quiet";  // 6 rows
  expect_ok("manip-compare", task + " --trajectories all.h5 -o all.json");
  std::vector<std::string> shards;
  nlohmann::json rows = nlohmann::json::array();
  for (const char* k : {"1", "2", "3", "4"}) {
    const std::string name = std::string("shard-") + k;
    expect_ok("manip-compare",
              task + " --shard " + k + "/4 --trajectories " + name + ".h5 -o " + name + ".json");
    for (auto& row : nlohmann::json::parse(read_text(work(name + ".json")))) rows.push_back(row);
    shards.push_back(name + ".h5");
  }
  expect_ok("manip-merge", shards[0] + " " + shards[1] + " " + shards[2] + " " + shards[3] + " -o merged.h5");
  expect_same_batch(read_trajectory(work("merged.h5")), read_trajectory(work("all.h5")));
  nlohmann::json all = nlohmann::json::parse(read_text(work("all.json")));
  ASSERT_EQ(rows.size(), all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    rows[i].erase("time_per_step");
    all[i].erase("time_per_step");
    EXPECT_EQ(rows[i], all[i]) << i;
  }
  EXPECT_EQ(all[4]["run"], "euclidean#1");
  EXPECT_EQ(rows[4]["run"], "euclidean#1");
}

const std::string kSweep = std::string(MANIP_SOURCE_DIR) + "/scripts/sweep/";

TEST_F(ManipMerge, SweepThroughGnuParallelMergesIntoTheSingleRun) {
  if (shell("command -v parallel").code != 0)
    GTEST_SKIP() << "GNU parallel is not installed (scripts/install-deps.sh installs it)";
  expect_ok("manip-track", batch + " -o all.h5");
  const auto r = shell(kSweep + "parallel.sh -n 3 -j 2 -o swept.h5 -- " + batch + " --threads 1");
  ASSERT_EQ(r.code, 0) << r.out;
  expect_same_batch(read_trajectory(work("swept.h5")), read_trajectory(work("all.h5")));
  EXPECT_EQ(files(), (std::set<std::string>{"all.h5", "swept.h5"})) << "the shard folder is removed";
  const auto failed = shell(kSweep + "parallel.sh -n 8 -o more.h5 -- " + batch);  // 7 cases
  EXPECT_EQ(failed.code, 2) << failed.out;
  // Whichever shard GNU parallel ran first reports it.
  EXPECT_NE(failed.out.find("/8: the batch has 7 case(s), fewer than 8 shards"), std::string::npos)
      << failed.out;
  EXPECT_EQ(files(), (std::set<std::string>{"all.h5", "swept.h5"}));
}

// The one-node Slurm of tests/support/slurm-localhost.sh in a folder of its own, stopped (the script waits
// for the daemons to exit) and removed when the test ends; a removal that fails is not an error.
class LocalSlurm {
 public:
  LocalSlurm()
      : dir_((std::filesystem::temp_directory_path() / ("manip-slurm-" + std::to_string(::getpid())))
                 .string()) {}
  ~LocalSlurm() {
    std::system((script() + " stop '" + dir_ + "' >/dev/null 2>&1").c_str());
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  LocalSlurm(const LocalSlurm&) = delete;
  LocalSlurm& operator=(const LocalSlurm&) = delete;
  std::string script() const { return std::string(MANIP_SOURCE_DIR) + "/tests/support/slurm-localhost.sh"; }
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
};

TEST_F(ManipMerge, SweepThroughASlurmJobArrayMergesIntoTheSingleRun) {
  const LocalSlurm slurm;
  const auto started = shell(slurm.script() + " start '" + slurm.dir() + "'");
  if (started.code != 0) GTEST_SKIP() << "no one-node Slurm on this host: " << started.out;
  expect_ok("manip-track", batch + " -o all.h5");
  const auto r =
      shell(". '" + slurm.dir() + "/env' && " + kSweep + "slurm.sh -n 3 -w -o swept.h5 -- " + batch);
  ASSERT_EQ(r.code, 0) << r.out;
  expect_same_batch(read_trajectory(work("swept.h5")), read_trajectory(work("all.h5")));
  EXPECT_EQ(files(), (std::set<std::string>{"all.h5", "swept.h5"})) << "the merge job removes the shards";
}

TEST_F(ManipMerge, BadShardValuesAreRefused) {
  for (const char* value : {"0/0", "3/2", "x", "1/", "0/3"}) {
    const auto r = refused("manip-track", batch + " --shard " + value + " -o out.h5");
    EXPECT_NE(
        r.err.find(std::string("--shard: expected K/N with 1 <= K <= N (e.g. 2/8), got '") + value + "'"),
        std::string::npos)
        << r.err;
  }
  const auto more = refused("manip-track", batch + " --shard 1/8 -o out.h5");
  EXPECT_NE(more.err.find("shard 1/8: the batch has 7 case(s), fewer than 8 shards"), std::string::npos)
      << more.err;
  const auto file_mode = refused("manip-compare", "--shard 1/2 all.h5");
  EXPECT_NE(file_mode.err.find("--shard: only with --controllers"), std::string::npos) << file_mode.err;
}

TEST_F(ManipMerge, MissingOverlappingAndMismatchedShardsAreRefused) {
  for (const char* k : {"1", "2", "3"})
    expect_ok("manip-track", batch + " --shard " + k + "/3 -o s" + k + ".h5");
  expect_ok("manip-track", batch + " --shard 2/3 --threads 1 -o again2.h5");
  expect_ok("manip-track", batch + " --gain-x 2 --shard 3/3 -o gain3.h5");
  expect_ok("manip-track", batch + " --shard 2/2 -o half2.h5");
  expect_ok("manip-track", batch + " -o whole.h5");
  expect_refused("s1.h5 s3.h5 -o m.h5", "manip-merge: missing shard(s) 2 of 3 (given: 2 files)");
  expect_refused("s1.h5 s2.h5 again2.h5 s3.h5 -o m.h5",
                 "manip-merge: s2.h5 and again2.h5 are both shard 2/3 (overlapping shards)");
  expect_refused("s1.h5 s2.h5 gain3.h5 -o m.h5", "manip-merge: gain3.h5: another batch than s1.h5");
  expect_refused("s1.h5 half2.h5 -o m.h5",
                 "manip-merge: half2.h5: shard 2/2 of 7 cases, but s1.h5 is shard 1/3 of 7 cases");
  expect_refused("s1.h5 whole.h5 -o m.h5", "manip-merge: whole.h5: not a shard file");
  expect_refused("s1.h5 s2.h5 s3.h5 -o s1.h5", "s1.h5");
  expect_refused("s1.h5 absent.h5 s3.h5 -o m.h5", "absent.h5: no such file");
}

}  // namespace
