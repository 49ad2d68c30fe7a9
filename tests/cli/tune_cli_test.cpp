// End-to-end tests of `sltune tune` and `sltune compare` on a small problem: exit codes, the
// files written (ROS 2 gain file, JSON and Markdown reports), how they fit together with
// `simulate` and `check`, and byte-identical output for the same seed.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <ostream>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "cli_util.hpp"
#include "sltune/control/sl_controller.hpp"
#include "sltune/io/controller_file.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/tune_file.hpp"

namespace sltune::test {
namespace {

namespace fs = std::filesystem;
using Design = sltune::control::Design<double>;

constexpr const char* kTiny = "tests/data/tiny_tune.yaml";  // relative to SLTUNE_SOURCE_DIR

// Every file under `dir` whose name contains ".tmp.".
std::vector<std::string> TemporaryFiles(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos)
      out.push_back(e.path().string());
  return out;
}

size_t Indent(const std::string& line) { return line.find_first_not_of(' '); }

class TuneCli : public CliTest {
 protected:
  TuneCli() : CliTest("sltune_tune_cli_test_") {}

  RunResult Tune(const fs::path& out, const std::string& extra = "", const std::string& env = "") const {
    return Run(std::string("tune ") + kTiny + " --out " + Quote(out.string()) +
                   " --max-evals 20 --threads 2" + extra,
               env);
  }

  // The environment that makes every write to a file whose path contains `match` fail with
  // ENOSPC (tests/fault/fail_write.cpp).
  static std::string FullDiskFor(const std::string& match) {
    return "LD_PRELOAD=" + Quote(SLTUNE_FAIL_WRITE_LIB) + " SLTUNE_FAIL_WRITE=" + Quote(match);
  }

  static sltune::tune::TuneProblem Tiny() {
    return sltune::io::load_tune_problem(std::string(SLTUNE_SOURCE_DIR) + "/" + kTiny);
  }
};

TEST_F(TuneCli, TuneWritesGainsAndReports) {
  const fs::path out = dir_ / "tuned";
  const RunResult r = Tune(out);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const std::set<std::string> files = FilesIn(out);
  for (const char* f : {"gains.yaml", "report.json", "report.md"})
    EXPECT_EQ(files.count(f), 1u) << f;
  EXPECT_TRUE(TemporaryFiles(dir_).empty());

  // A ROS 2 parameter file: one top-level node whose only key is ros__parameters.
  const std::string text = ReadFile(out / "gains.yaml");
  std::vector<std::string> top, second;
  const std::regex ros_double(R"(-?[0-9]+(\.[0-9]+)?([eE][-+]?[0-9]+)?)");
  std::set<std::string> values;
  for (const std::string& line : Lines(text)) {
    if (line.empty() || line[Indent(line)] == '#') continue;
    if (Indent(line) == 0) top.push_back(line);
    if (Indent(line) == 2) second.push_back(line);
    if (Indent(line) != 4) continue;
    const size_t colon = line.find(':');
    ASSERT_NE(colon, std::string::npos) << line;
    const std::string key = line.substr(4, colon - 4);
    for (const auto& name : Design::kNames)
      if (key == name) {
        const std::string v = line.substr(colon + 2);
        EXPECT_TRUE(std::regex_match(v, ros_double)) << line;
        EXPECT_NE(v.find_first_of(".eE"), std::string::npos) << "not a ROS 2 double: " << line;
        values.insert(key);
      }
  }
  ASSERT_EQ(top.size(), 1u) << text;
  EXPECT_EQ(top[0].back(), ':');
  EXPECT_EQ(second, std::vector<std::string>{"  ros__parameters:"}) << text;
  EXPECT_EQ(values.size(), static_cast<size_t>(Design::kSize)) << text;

  const sltune::tune::TuneProblem tiny = Tiny();
  const sltune::io::GainSet g = sltune::io::load_gains((out / "gains.yaml").string(), tiny.sim);
  ASSERT_TRUE(g.all.has_value());
  EXPECT_TRUE(g.per_case.empty());
  EXPECT_TRUE(tiny.space.contains(*g.all));
  EXPECT_GE(sltune::control::condition21_margin(*g.all, g.all->k1_0, g.all->k2_0),
            tiny.eval.constraints.condition21_margin);

  // report.json holds the same design and is consistent with the run.
  const nlohmann::json rep = nlohmann::json::parse(ReadFile(out / "report.json"));
  ASSERT_EQ(rep.at("results").size(), 1u);
  const auto& res = rep.at("results")[0];
  for (int k = 0; k < Design::kSize; ++k)
    EXPECT_EQ(res.at("design").at(std::string(Design::kNames[k])).get<double>(), (*g.all)[k])
        << Design::kNames[k];
  EXPECT_TRUE(std::isfinite(res.at("objective").get<double>()));
  EXPECT_EQ(rep.at("optimizer").at("max_evals").get<int>(), 20);
  EXPECT_LE(rep.at("evaluations").get<int>(), 21);
  EXPECT_EQ(res.at("case_mode_cost").size(),
            tiny.sim.cases.size() * tiny.eval.objective.modes.size());
  EXPECT_EQ(ReadFile(out / "report.md").rfind("# ", 0), 0u);
  EXPECT_EQ(rep.at("substeps").at("setting"), "auto");
  for (const auto& c : tiny.sim.cases)
    for (const char* m : {"continuous", "sampled"})
      EXPECT_EQ(rep.at("substeps").at("training").at(c.name).at(m).get<int>(), 1) << c.name << m;

  // The gain file works with simulate and check.
  const fs::path sim = dir_ / "sim";
  const RunResult s = Run(std::string("simulate ") + kTiny + " --gains " +
                          Quote((out / "gains.yaml").string()) + " --out " + Quote(sim.string()));
  ASSERT_EQ(s.code, 0) << s.err;
  const std::set<std::string> sim_files = FilesIn(sim);
  for (const char* f : {"wave.csv", "hold.csv", "summary.json"})
    EXPECT_EQ(sim_files.count(f), 1u) << f;
  const nlohmann::json summary = nlohmann::json::parse(ReadFile(sim / "summary.json"));
  for (const auto& c : summary.at("cases"))
    for (int k = 0; k < Design::kSize; ++k)
      EXPECT_EQ(c.at("gains").at(std::string(Design::kNames[k])).get<double>(), (*g.all)[k]);
  const RunResult c =
      Run(std::string("check ") + kTiny + " --gains " + Quote((out / "gains.yaml").string()));
  EXPECT_EQ(c.code, 0) << c.out << c.err;
}

TEST_F(TuneCli, UnknownOptimizerExitCode2) {
  const fs::path out = dir_ / "tuned";
  const RunResult r = Tune(out, " --optimizer nlopt:LN_NOPE");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(OneErrorLine(r.err, std::string(kTiny) + ": "));
  EXPECT_NE(r.err.find("nlopt:LN_NOPE"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(TuneCli, OptimizerNeedingASubOptimiserExitCode2) {
  const fs::path out = dir_ / "tuned";
  const RunResult r = Tune(out, " --optimizer nlopt:G_MLSL");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(OneErrorLine(r.err, std::string(kTiny) + ": optimizer: "));
  EXPECT_NE(r.err.find("'nlopt:G_MLSL' is not supported"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("LN_COBYLA"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(TuneCli, CompareTunedWithProblemGains) {
  const fs::path out = dir_ / "tuned";
  ASSERT_EQ(Tune(out).code, 0);
  const fs::path cmp = dir_ / "cmp";
  const RunResult r =
      Run(std::string("compare ") + kTiny + " --gains " + Quote((out / "gains.yaml").string()) +
          " --paper --threads 2 --out " + Quote(cmp.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::set<std::string> files = FilesIn(cmp);
  for (const char* f : {"compare.md", "compare.json"}) EXPECT_EQ(files.count(f), 1u) << f;
  EXPECT_TRUE(TemporaryFiles(dir_).empty());
  EXPECT_FALSE(ReadFile(cmp / "compare.md").empty());

  const sltune::tune::TuneProblem tiny = Tiny();
  const nlohmann::json j = nlohmann::json::parse(ReadFile(cmp / "compare.json"));
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 2u);  // the validation set and the true plant
  EXPECT_EQ(j[0].at("plants").get<int>(), 8);
  EXPECT_EQ(j[1].at("plants").get<int>(), 1);
  for (const auto& c : j) {
    SCOPED_TRACE(c.at("plant_set").get<std::string>());
    EXPECT_EQ(c.at("sets").get<std::vector<std::string>>(),
              (std::vector<std::string>{"tuned", "problem gains"}));
    std::set<std::pair<std::string, std::string>> seen;
    for (const auto& row : c.at("rows")) {
      seen.insert({row.at("case").get<std::string>(), row.at("mode").get<std::string>()});
      for (const char* set : {"tuned", "problem gains"}) {
        ASSERT_TRUE(row.at("sets").contains(set));
        const int diverged = row.at("sets").at(set).at("diverged").get<int>();
        EXPECT_GE(diverged, 0);
        EXPECT_LE(diverged, c.at("plants").get<int>());
      }
      EXPECT_LE(row.at("common_plants").get<int>(), c.at("plants").get<int>());
    }
    std::set<std::pair<std::string, std::string>> want;
    for (const auto& cs : tiny.sim.cases)
      for (const char* m : {"continuous", "sampled"}) want.insert({cs.name, m});
    EXPECT_EQ(seen, want);
    EXPECT_EQ(c.at("rows").size(), want.size());
    // The verdict of the tuned set against the problem's gains, read back against the rows.
    ASSERT_EQ(c.at("dominance").size(), 1u);
    const auto& dom = c.at("dominance")[0];
    EXPECT_EQ(dom.at("set"), "tuned");
    EXPECT_EQ(dom.at("reference"), "problem gains");
    ASSERT_EQ(dom.at("per_case_mode").size(), c.at("rows").size());
    bool all = true;
    for (size_t k = 0; k < c.at("rows").size(); ++k) {
      const auto &row = c.at("rows")[k], &d = dom.at("per_case_mode")[k];
      EXPECT_EQ(d.at("case"), row.at("case"));
      EXPECT_EQ(d.at("mode"), row.at("mode"));
      const auto &a = row.at("sets").at("tuned"), &b = row.at("sets").at("problem gains");
      if (a.at("ise_mean").is_null() || b.at("ise_mean").is_null()) {
        EXPECT_FALSE(d.at("dominates").get<bool>());
        all = false;
        continue;
      }
      const double ratio = a.at("ise_mean").get<double>() / b.at("ise_mean").get<double>();
      EXPECT_NEAR(d.at("ise_ratio").get<double>(), ratio, 1e-12 * ratio);
      bool dominates = a.at("diverged").get<int>() == 0 && ratio < 1;
      for (const auto& [coord, peak] : a.at("peak_abs_u").items())
        dominates = dominates && peak.get<double>() <= b.at("peak_abs_u").at(coord).get<double>();
      EXPECT_EQ(d.at("dominates").get<bool>(), dominates) << row.at("case") << " " << row.at("mode");
      all = all && dominates;
    }
    EXPECT_EQ(dom.at("dominates_everywhere").get<bool>(), all);
  }
}

// An output folder that cannot be written fails before the first rollout, with its own exit
// code (3, not "bad input"), the path and the system's reason, and leaves nothing behind.
TEST_F(TuneCli, UnwritableOutputFailsBeforeTuningWithExitCode3) {
  const fs::path out = dir_ / "full";
  const RunResult r = Tune(out, "", FullDiskFor(".sltune-probe"));
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_TRUE(OneErrorLine(r.err, out.string() + ": output folder is not writable: No space left on device"));
  EXPECT_EQ(r.out.find("objective"), std::string::npos) << r.out;  // nothing was tuned
  EXPECT_TRUE(FilesIn(out).empty());
}

// The disk fills up while the results are written: exit 3 naming the file, no half-written
// gain file and no temporary file left behind.
TEST_F(TuneCli, FullDiskWhileWritingResultsExitsWith3AndLeavesNoHalfFile) {
  const fs::path out = dir_ / "full";
  const RunResult r = Tune(out, "", FullDiskFor("gains.yaml"));
  EXPECT_EQ(r.code, 3) << r.out << r.err;
  EXPECT_TRUE(OneErrorLine(r.err, (out / "gains.yaml").string() + ": cannot write file: No space left on device"));
  EXPECT_FALSE(fs::exists(out / "gains.yaml"));
  EXPECT_TRUE(TemporaryFiles(dir_).empty());
}


// A journal cut short by a crash in the middle of a record: --resume drops the partial record
// with a warning, replays the rest and ends with the gains (and the journal) of the
// uninterrupted run, byte for byte.
TEST_F(TuneCli, ResumeFromATruncatedJournalGivesTheUninterruptedResult) {
  const fs::path a = dir_ / "a", b = dir_ / "b";
  ASSERT_EQ(Tune(a).code, 0);
  const std::string journal = ReadFile(a / "journal.jsonl");
  const std::vector<std::string> lines = LinesWithNewline(journal);
  ASSERT_GT(lines.size(), 15u);  // a header and one record per evaluation
  fs::create_directories(b);
  std::string cut;
  for (size_t i = 0; i < 10; ++i) cut += lines[i];
  cut += lines[10].substr(0, lines[10].size() / 2);
  WriteFile(b / "journal.jsonl", cut);
  const RunResult r = Tune(b, " --resume");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("journal.jsonl:11: dropped a truncated last record"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("replaying 9 recorded evaluation(s)"), std::string::npos) << r.err;
  EXPECT_EQ(ReadFile(b / "gains.yaml"), ReadFile(a / "gains.yaml"));
  EXPECT_EQ(ReadFile(b / "journal.jsonl"), journal);
}

// A damaged record (not a cut-short last line), a journal of other options, or none at all:
// refused with one line naming the file (and the line), exit 2, nothing tuned.
TEST_F(TuneCli, ResumeRefusesAJournalItCannotTrust) {
  const fs::path a = dir_ / "a";
  ASSERT_EQ(Tune(a).code, 0);
  const fs::path journal = a / "journal.jsonl";
  const std::string good = ReadFile(journal);

  std::vector<std::string> lines = LinesWithNewline(good);
  lines[5][20] = lines[5][20] == '1' ? '2' : '1';  // one changed character in record 5
  std::string bad;
  for (const auto& l : lines) bad += l;
  WriteFile(journal, bad);
  RunResult r = Tune(a, " --resume");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(OneErrorLine(r.err, journal.string() + ":6:1: corrupt record")) << r.err;

  WriteFile(journal, good);
  r = Tune(a, " --seed 7 --resume");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(OneErrorLine(r.err, journal.string() + ":1:1: the journal is of another run")) << r.err;

  r = Tune(dir_ / "empty", " --resume");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(OneErrorLine(r.err, (dir_ / "empty" / "journal.jsonl").string() + ": --resume: no journal")) << r.err;
}

// A journal line with `edit` applied to its JSON, sealed again with its checksum (the format's
// FNV-1a 64 of the JSON text, in hex, after a space).
std::string Resealed(const std::string& line, const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j = nlohmann::json::parse(line.substr(0, line.rfind(' ')));
  edit(j);
  const std::string body = j.dump();
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : body) h = (h ^ c) * 1099511628211ull;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return body + " " + hex + "\n";
}

// A journal written by another build (its header names it) resumes once this build reproduces
// its first record bit for bit, to the uninterrupted run's gains and records; one whose first
// record this build does not reproduce is refused in one line naming the record, exit 2.
TEST_F(TuneCli, ResumeOfAnotherBuildsJournalIsConfirmedByItsFirstRecord) {
  const fs::path a = dir_ / "a", b = dir_ / "b";
  ASSERT_EQ(Tune(a).code, 0);
  const std::vector<std::string> lines = LinesWithNewline(ReadFile(a / "journal.jsonl"));
  ASSERT_GT(lines.size(), 15u);
  const std::string header =
      Resealed(lines[0], [](nlohmann::json& j) { j["build"] = "GNU 99, another build"; });
  fs::create_directories(b);
  std::string cut = header;
  for (size_t i = 1; i < 10; ++i) cut += lines[i];
  WriteFile(b / "journal.jsonl", cut);
  RunResult r = Tune(b, " --resume");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(ReadFile(b / "gains.yaml"), ReadFile(a / "gains.yaml"));
  std::string rest;
  for (size_t i = 1; i < lines.size(); ++i) rest += lines[i];
  EXPECT_EQ(ReadFile(b / "journal.jsonl"), header + rest);

  cut = header + Resealed(lines[1], [](nlohmann::json& j) { j["f"] = "0x1p+0"; });
  for (size_t i = 2; i < 10; ++i) cut += lines[i];
  WriteFile(b / "journal.jsonl", cut);
  r = Tune(b, " --resume");
  EXPECT_EQ(r.code, 2);
  ASSERT_EQ(r.err.rfind("resuming: replaying 9 recorded evaluation(s)\n", 0), 0u) << r.err;
  EXPECT_TRUE(OneErrorLine(r.err.substr(r.err.find('\n') + 1), (b / "journal.jsonl").string() +
                                      ":2:1: written by another build (GNU 99, another build), "
                                      "whose evaluation 1 differs from this build's"))
      << r.err;
}

// The front from a finished tune (--from): its point at the problem's own budget is that tune's,
// replayed from its journal (the same gains file, byte for byte; the journal left as it was);
// another run's journal or a front without the problem's budget is refused with exit 2.
TEST_F(TuneCli, FrontFromAFinishedTuneTakesItsPointAtTheProblemsBudget) {
  const fs::path a = dir_ / "a", f = dir_ / "f";
  ASSERT_EQ(Tune(a).code, 0);
  const std::string journal = ReadFile(a / "journal.jsonl");
  const RunResult r = Tune(f, " --front 1.2,1.5 --from " + Quote(a.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(ReadFile(f / "front" / "1.5" / "gains.yaml"), ReadFile(a / "gains.yaml"));
  EXPECT_TRUE(fs::exists(f / "front" / "1.2" / "gains.yaml"));
  EXPECT_EQ(ReadFile(a / "journal.jsonl"), journal);

  // Into the same folder (--overwrite: it holds the front above): refused before it is touched.
  RunResult bad = Tune(f, " --overwrite --seed 7 --front 1.2,1.5 --from " + Quote(a.string()));
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(OneErrorLine(bad.err, (a / "journal.jsonl").string() +
                                        ":1:1: the journal is of another run"))
      << bad.err;
  bad = Tune(f, " --overwrite --front 1.2,1.3 --from " + Quote(a.string()));
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(OneErrorLine(bad.err, a.string() + ": --from: the front has no point at the "
                                                 "problem's own peak budget 1.5"))
      << bad.err;
  // A front against settled error: the tiny problem sets no allowance, so none of its points
  // is that tune; written with what its budgets are.
  bad = Tune(f, " --overwrite --front-of settled --front 1.5,2 --from " + Quote(a.string()));
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(OneErrorLine(bad.err, a.string() + ": --from: the problem sets no "
                                                 "constraints.settled_rms_relative"))
      << bad.err;
  const fs::path s = dir_ / "s";
  ASSERT_EQ(Tune(s, " --front-of settled --front 1.5,2").code, 0);
  EXPECT_NE(ReadFile(s / "front.json").find("\"front_of\": \"settled\""), std::string::npos);
  EXPECT_NE(ReadFile(f / "front.json").find("\"front_of\": \"peak\""), std::string::npos);
  bad = Tune(s, " --front-of force --front 1.5");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--front-of"), std::string::npos) << bad.err;
}

// A tune of a URDF problem writes the gain file of its controller: under the node named, with
// what the controller needs of the problem, which io::load_controller builds back into the
// controller whose u is the sampled rollout's.
TEST_F(TuneCli, GainsOfAUrdfProblemNameTheirNodeAndBuildTheirController) {
  const fs::path out = dir_ / "tuned";
  const std::string problem = source_path("tests/data/tiny_urdf_tune.yaml");
  const RunResult r = Run("tune " + Quote(problem) + " --out " + Quote(out.string()) +
                          " --max-evals 4 --threads 2 --no-box --node-name arm_controller");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const std::string gains = (out / "gains.yaml").string();
  EXPECT_EQ(Lines(ReadFile(gains)).at(1), "arm_controller:");
  const sim::Problem p = io::load_problem(problem);
  const io::GainSet g = io::load_gains(gains, p);
  EXPECT_EQ(g.node, "arm_controller");
  EXPECT_EQ(g.metadata.at("sample_time"), "0.01");
  EXPECT_EQ(g.metadata.at("modes"), "continuous, sampled");
  EXPECT_EQ(g.metadata.at("urdf"),
            fs::absolute(source_path("robots/arm2.urdf")).lexically_normal().string());
  EXPECT_EQ(g.metadata.at("nominal.links.link2.mass"), "1.2");
  ASSERT_TRUE(g.all.has_value());
  control::AnySampledController c = io::load_controller(gains);
  sim::Trace trace(2, 0);
  sim::simulate(p, p.cases.front(), *g.all, sim::Mode::kSampled, &trace);
  ASSERT_GT(trace.used, 1);
  for (int k = 0; k < trace.used; ++k) {
    const auto row = trace.rows.row(k);
    double ref[3][2];
    for (int i = 0; i < 2; ++i)
      p.cases.front().reference[i].eval(k * p.settings.step, ref[0][i], ref[1][i], ref[2][i]);
    const VecX<double> u = c.step({&row(1), 2}, {&row(3), 2}, ref[0], ref[1], ref[2]);
    ASSERT_EQ(Bits(u(0)), Bits(row(7))) << "sample " << k;
    ASSERT_EQ(Bits(u(1)), Bits(row(8))) << "sample " << k;
  }
}

TEST_F(TuneCli, ANodeNameRosRefusesExitCode2) {
  const fs::path out = dir_ / "tuned";
  const RunResult r = Tune(out, " --node-name 2arm");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(OneErrorLine(r.err,
                           "--node-name: '2arm' is not a ROS 2 node name; expected "
                           "letters, digits and underscores"))
      << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// Two tunes into one folder: the second is refused while the first holds the folder's lock.
TEST_F(TuneCli, ASecondTuneIntoTheSameFolderIsRefused) {
  const fs::path a = dir_ / "a";
  fs::create_directories(a);
  const int fd = ::open((a / ".sltune.lock").c_str(), O_RDWR | O_CREAT, 0666);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);  // as a running tune holds it
  const RunResult r = Tune(a);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(OneErrorLine(r.err, a.string() + ": another sltune tune is writing into this folder")) << r.err;
  ::close(fd);
  EXPECT_EQ(Tune(a).code, 0);  // once it is released
}

// A repeated command loses nothing: a tune into a folder that holds a finished tune, an
// unfinished one of the same problem or another run's journal is refused in one line that says
// which (and that --resume continues the unfinished one), exit 2, the folder untouched;
// --overwrite replaces it. compare and verify refuse to replace each other's files likewise.
TEST_F(TuneCli, ASecondRunOverAFolderOfResultsIsRefusedWithoutOverwrite) {
  const fs::path a = dir_ / "a";
  ASSERT_EQ(Tune(a).code, 0);
  const std::string gains = ReadFile(a / "gains.yaml"), journal = ReadFile(a / "journal.jsonl");
  RunResult r = Tune(a);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(OneErrorLine(r.err, a.string() + ": holds a finished tune (gains.yaml, journal.jsonl); "
                                               "--overwrite replaces it"))
      << r.err;
  EXPECT_EQ(ReadFile(a / "gains.yaml"), gains);
  EXPECT_EQ(ReadFile(a / "journal.jsonl"), journal);

  // Killed after 5 evaluations: the journal alone.
  const std::vector<std::string> lines = LinesWithNewline(journal);
  ASSERT_GT(lines.size(), 6u);
  const fs::path b = dir_ / "b";
  fs::create_directories(b);
  std::string cut;
  for (size_t i = 0; i < 6; ++i) cut += lines[i];
  WriteFile(b / "journal.jsonl", cut);
  r = Tune(b);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(OneErrorLine(r.err, b.string() + ": holds an unfinished tune of this problem "
                                               "(journal.jsonl, 5 evaluations); --resume "
                                               "continues it, --overwrite replaces it"))
      << r.err;
  r = Tune(b, " --seed 9");  // other options: not this tune's
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(OneErrorLine(r.err, b.string() + ": holds another tune's journal")) << r.err;
  EXPECT_EQ(ReadFile(b / "journal.jsonl"), cut);
  ASSERT_EQ(Tune(b, " --resume").code, 0);
  EXPECT_EQ(ReadFile(b / "gains.yaml"), gains);

  r = Tune(a, " --seed 9 --overwrite");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(ReadFile(a / "journal.jsonl"), journal);  // another run's, from its start
  EXPECT_EQ(Tune(a, " --overwrite --resume").code, 2);  // one or the other

  const fs::path cmp = dir_ / "cmp", ver = dir_ / "ver";
  const std::string gains_file = Quote((a / "gains.yaml").string());
  for (const auto& [command, refusal] :
       {std::pair{std::string("compare ") + kTiny + " --gains " + gains_file + " --paper --out " +
                      Quote(cmp.string()),
                  cmp.string() + ": holds a comparison (compare.md, compare.json); "},
        std::pair{std::string("verify ") + kTiny + " --paper --points 4 --iterations 1 " +
                      "--epsilon 0.5 --out " + Quote(ver.string()),
                  ver.string() + ": holds a verification (verify.md, verify.json); "}}) {
    ASSERT_EQ(Run(command).code, 0);
    r = Run(command);
    EXPECT_EQ(r.code, 2);
    EXPECT_TRUE(OneErrorLine(r.err, refusal + "--overwrite replaces it")) << r.err;
    EXPECT_EQ(Run(command + " --overwrite").code, 0);
  }
}

// verify signs off with its exit code: 1 when a set of --gains diverges on a plant of the box
// or violates on a certificate plant, else 0; the problem's own gains (--paper) are there to
// compare with, whatever they do. On tiny_tune.yaml's box they diverge (a wave case with the
// largest disturbance): as --paper, exit 0; as --gains, exit 1. Tuned gains that hold: 0.
TEST_F(TuneCli, VerifyExitsOneWhenTheGainsUnderTestFailTheBox) {
  const fs::path tuned = dir_ / "tuned";
  ASSERT_EQ(Tune(tuned).code, 0);
  const sim::Problem p = io::load_problem(std::string(SLTUNE_SOURCE_DIR) + "/" + kTiny);
  io::GainSet own;
  for (const sim::Scenario& c : p.cases) own.per_case[c.name] = c.design;
  fs::create_directory(dir_ / "own");  // a set is labelled by its folder
  io::write_gains((dir_ / "own" / "gains.yaml").string(), own);
  const std::string verify = std::string("verify ") + kTiny + " --points 16 --iterations 2 ";
  RunResult r = Run(verify + "--paper");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("problem gains: diverges in"), std::string::npos) << r.out;
  r = Run(verify + "--gains " + Quote((dir_ / "own" / "gains.yaml").string()));
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("own: diverges in"), std::string::npos) << r.out;
  r = Run(verify + "--gains " + Quote((tuned / "gains.yaml").string()));
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("tuned: no diverging plant found; certificate: at most 0 of 688"),
            std::string::npos)
      << r.out;
}

// tests/data/ppr_small.yaml with k1d's box cut to [0.1, 1]: the paper's gains have k1d = 1 and
// the tuner wants more, so it ends on the maximum, and the summary, report.md and report.json
// say so with the key that widens it; per case, each names its case.
TEST_F(TuneCli, AParameterOnABoundOfTheBoxIsNamedWithTheKeyToWiden) {
  std::string yaml = ReadFile(source_path("tests/data/ppr_small.yaml"));
  const std::string box = "k1d:     {min: 0.1, max: 20}";
  ASSERT_NE(yaml.find(box), std::string::npos);
  yaml.replace(yaml.find(box), box.size(), "k1d:     {min: 0.1, max: 1}");
  const fs::path problem = dir_ / "narrow.yaml", out = dir_ / "tuned";
  WriteFile(problem, yaml);
  const RunResult r = Run("tune " + Quote(problem.string()) + " --max-evals 40 --threads 2 --out " +
                          Quote(out.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string line = "at a bound of design: k1d = 1 (upper; widen design.k1d.max if the robot allows)";
  EXPECT_NE(r.out.find(line + "\n"), std::string::npos) << r.out;
  EXPECT_NE(ReadFile(out / "report.md").find("- " + line + "\n"), std::string::npos);
  const nlohmann::json rep = nlohmann::json::parse(ReadFile(out / "report.json"));
  ASSERT_TRUE(rep.at("at_bounds").is_array());
  ASSERT_GE(rep.at("at_bounds").size(), 1u);
  const nlohmann::json& k1d = rep.at("at_bounds")[0];
  EXPECT_EQ(k1d.at("name"), "k1d");
  EXPECT_EQ(k1d.at("bound"), "upper");
  EXPECT_EQ(k1d.at("value").get<double>(), 1.0);
  EXPECT_FALSE(k1d.contains("case"));
  const auto tp = io::load_tune_problem(problem.string());
  const io::GainSet g = io::load_gains((out / "gains.yaml").string(), tp.sim);
  EXPECT_EQ(g.all->k1d, 1.0);
  // Every parameter it names is on a bound of the box, within 1e-3 of it on its log scale.
  for (const auto& b : rep.at("at_bounds")) {
    const int k = static_cast<int>(
        std::find(Design::kNames.begin(), Design::kNames.end(), b.at("name").get<std::string>()) -
        Design::kNames.begin());
    ASSERT_LT(k, Design::kSize);
    const auto& p = tp.space.p[k];
    const double bound = b.at("bound") == "upper" ? p.hi : p.lo;
    EXPECT_LE(std::abs(std::log(b.at("value").get<double>() / bound)),
              1e-3 * std::log(p.hi / p.lo));
    EXPECT_EQ(b.at("value").get<double>(), (*g.all)[k]);
  }

  const fs::path per = dir_ / "per_case";
  const RunResult pc = Run("tune " + Quote(problem.string()) +
                           " --max-evals 40 --threads 2 --per-case --out " + Quote(per.string()));
  ASSERT_EQ(pc.code, 0) << pc.err;
  const nlohmann::json pj = nlohmann::json::parse(ReadFile(per / "report.json"));
  ASSERT_GE(pj.at("at_bounds").size(), 1u);
  for (const auto& b : pj.at("at_bounds")) {
    const std::string c = b.at("case").get<std::string>();
    EXPECT_TRUE(c == "case_I" || c == "case_III") << c;
    EXPECT_NE(pc.out.find(c + ": " + b.at("name").get<std::string>() + " = "), std::string::npos)
        << pc.out;
  }
}

// problems/arm2_urdf.yaml on a 4 s horizon with a tuning section whose only peak limits are
// absolute: `peak_u` as given.
std::string Arm2WithAbsoluteLimits(const std::string& peak_u) {
  std::string yaml = ReadFile(source_path("problems/arm2_urdf.yaml"));
  auto replace = [&](const std::string& from, const std::string& to) {
    ASSERT_NE(yaml.find(from), std::string::npos) << from;
    yaml.replace(yaml.find(from), from.size(), to);
  };
  replace("file: ../robots/arm2.urdf", "file: " + source_path("robots/arm2.urdf"));
  replace("horizon: 30", "horizon: 4");
  replace("settling_time: 10", "settling_time: 2");
  replace("from: 15, to: 16", "from: 2, to: 2.5");
  return yaml + R"(
uncertainty:
  parameters:
    links.link1.mass: {relative: 0.2}
    links.link2.mass: {relative: 0.2}
  include: [true]
  training: {method: sobol, count: 4, seed: 1}
  validation: {method: uniform, count: 8, seed: 2}
objective:
  modes: [continuous, sampled]
  normalise: problem_gains
constraints:
  condition21_margin: 0.1
  peak_u: )" + peak_u + R"(
design:
  k1d:     {min: 0.1, max: 50}
  k2d:     {min: 0.1, max: 50}
  alpha1:  {min: 0.01, max: 20}
  alpha2:  {min: 0.01, max: 20}
  alpha_d: {min: 0.01, max: 20}
  k1_0:    {min: 0.1, max: 50}
  k2_0:    {min: 0.1, max: 50}
optimizer:
  stages: [nlopt:LN_COBYLA]
  max_evals: 30
)";
}

// Without constraints.peak_u_relative there is no relative peak budget: report.md says so, names
// the absolute limits per joint (the URDF's efforts, robots/arm2.urdf: 50 and 30 N m, and the
// fraction the training plants were held to), claims "within the budget" nowhere, and says
// whether every peak of the tuned gains is within the limits as `compare` measures them.
TEST_F(TuneCli, ReportOfAProblemWithAbsoluteLimitsAloneHasNoRelativeBudget) {
  struct Limits {
    std::string yaml, named;
  };
  for (const Limits& l :
       {Limits{"{urdf: 0.9}", "Absolute peak limits: q1 50, q2 30, the effort limits of " +
                                  source_path("robots/arm2.urdf") +
                                  " (the training plants held to 0.9 × them)."},
        Limits{"{q1: 10, q2: 5}", "Absolute peak limits: q1 10, q2 5."}}) {
    SCOPED_TRACE(l.yaml);
    const fs::path problem = dir_ / "arm2.yaml", out = dir_ / "tuned", cmp = dir_ / "compare";
    fs::remove_all(out);
    fs::remove_all(cmp);
    WriteFile(problem, Arm2WithAbsoluteLimits(l.yaml));
    const RunResult t = Run("tune " + Quote(problem.string()) + " --threads 2 --out " +
                            Quote(out.string()));
    ASSERT_EQ(t.code, 0) << t.err;
    const std::string md = ReadFile(out / "report.md");
    EXPECT_NE(md.find("No relative peak budget (constraints.peak_u_relative is not set)"),
              std::string::npos)
        << md;
    EXPECT_EQ(md.find("within the budget"), std::string::npos) << md;
    EXPECT_EQ(md.find("Budget: "), std::string::npos) << md;
    EXPECT_NE(md.find(l.named), std::string::npos) << md;

    // The tuned gains' largest peak per joint on the validation plants and the true plant.
    const RunResult c = Run("compare " + Quote(problem.string()) + " --gains " +
                            Quote((out / "gains.yaml").string()) + " --paper --out " +
                            Quote(cmp.string()));
    ASSERT_EQ(c.code, 0) << c.err;
    const nlohmann::json j = nlohmann::json::parse(ReadFile(cmp / "compare.json"));
    const sltune::tune::TuneProblem tp = io::load_tune_problem(problem.string());
    const std::vector<double>& limit = tp.eval.constraints.verdict_peak_limits();
    std::vector<double> peak(2, 0.0);
    for (const auto& set : j)
      for (const auto& row : set.at("rows")) {
        const auto& tuned = row.at("sets").at(set.at("sets")[0].get<std::string>());
        ASSERT_EQ(tuned.at("diverged").get<int>(), 0);
        for (int i = 0; i < 2; ++i)
          peak[i] =
              std::max(peak[i], tuned.at("peak_abs_u").at(i == 0 ? "q1" : "q2").get<double>());
      }
    const bool within = peak[0] <= limit[0] && peak[1] <= limit[1];
    EXPECT_EQ(md.find("Every peak |u_i| of the tuned gains on these plants is within its limit") !=
                  std::string::npos,
              within)
        << md;
    EXPECT_EQ(md.find("Above its limit on these plants: ") != std::string::npos, !within) << md;
    EXPECT_EQ(md.find("keep every peak |u_i| within its absolute limit") != std::string::npos,
              md.find("## Verdict: adopt") != std::string::npos)
        << md;
  }
}

TEST_F(TuneCli, SameSeedGivesByteIdenticalGains) {
  const fs::path a = dir_ / "a", b = dir_ / "b";
  ASSERT_EQ(Tune(a, " --seed 3").code, 0);
  ASSERT_EQ(Tune(b, " --seed 3").code, 0);
  const std::string ga = ReadFile(a / "gains.yaml"), gb = ReadFile(b / "gains.yaml");
  ASSERT_FALSE(ga.empty());
  EXPECT_EQ(ga, gb);
}

}  // namespace
}  // namespace sltune::test

namespace sltune::test {
namespace {

// The problem of the long tunes: problems/ppr_robust.yaml itself in Release, a small problem of
// its shape under the sanitizer (the kill -9 test took 16 minutes there with the real one).
const char* LongTuneProblem() {
  return kSanitized ? "tests/data/ppr_small.yaml" : "problems/ppr_robust.yaml";
}

// Starts `sltune tune LongTuneProblem() --out DIR EXTRA...` (output discarded); returns its pid.
pid_t StartLongTune(const fs::path& dir, std::vector<std::string> extra = {}) {
  std::vector<std::string> args{SLTUNE_CLI, "tune", LongTuneProblem(), "--out", dir.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::chdir(SLTUNE_SOURCE_DIR) != 0) ::_exit(127);
    const int devnull = ::open("/dev/null", O_WRONLY);
    ::dup2(devnull, STDOUT_FILENO);
    ::dup2(devnull, STDERR_FILENO);
    ::execv(SLTUNE_CLI, argv.data());
    ::_exit(127);
  }
  return pid;
}

// Waits until DIR/journal.jsonl holds the header and `records` evaluations (a minute at most),
// so that a signal reaches the tune in the middle of its search, however fast the build.
void WaitForRecords(const fs::path& dir, long records) {
  const auto recorded = [&] {
    const std::string j = ReadFile(dir / "journal.jsonl");
    return std::count(j.begin(), j.end(), '\n') - 1;
  };
  for (int i = 0; i < 1200 && recorded() < records; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_GE(recorded(), records) << "the tune recorded too few evaluations within a minute";
}

// The exit status of `pid` once it ends (-1 if it did not exit normally).
int ExitCode(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

struct StopSignal {
  int sig, code;
};
void PrintTo(const StopSignal& s, std::ostream* os) { *os << strsignal(s.sig); }

class TuneCliSignal : public testing::TestWithParam<StopSignal> {};

// Ctrl-C (SIGINT) or a batch scheduler's SIGTERM in the middle of a long tune: the run stops,
// writes complete files (the best design so far, the report marked interrupted) and exits
// 128 + the signal.
TEST_P(TuneCliSignal, WritesCompleteFilesAndExits128PlusTheSignal) {
  const fs::path dir = fs::temp_directory_path() / ("sltune_signal_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const pid_t pid = StartLongTune(dir);
  ASSERT_GE(pid, 0);
  WaitForRecords(dir, 20);  // well into the first run of the pipeline, long before its end
  ASSERT_EQ(::kill(pid, GetParam().sig), 0);
  EXPECT_EQ(ExitCode(pid), GetParam().code);
  const auto report = nlohmann::json::parse(ReadFile(dir / "report.json"));
  EXPECT_TRUE(report.at("interrupted").get<bool>());
  const sim::Problem p = io::load_problem(source_path(LongTuneProblem()));
  const io::GainSet g = io::load_gains((dir / "gains.yaml").string(), p);
  ASSERT_TRUE(g.all.has_value());
  EXPECT_GT(control::condition21_margin(*g.all, g.all->k1_0, g.all->k2_0), 0);
  EXPECT_NE(ReadFile(dir / "report.md").find("Tuning report"), std::string::npos);
  EXPECT_TRUE(TemporaryFiles(dir).empty());
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Tune, TuneCliSignal,
                         testing::Values(StopSignal{SIGINT, 130}, StopSignal{SIGTERM, 143}),
                         [](const testing::TestParamInfo<StopSignal>& info) {
                           return std::string(info.param.sig == SIGINT ? "SIGINT" : "SIGTERM");
                         });

// kill -9 in the middle of a tune loses nothing: --resume replays the journal and ends with the
// gains of the uninterrupted run, byte for byte.
TEST(TuneCliResume, AfterKillDashNineGivesTheUninterruptedGains) {
  const fs::path root = fs::temp_directory_path() / ("sltune_kill9_" + std::to_string(::getpid()));
  fs::remove_all(root);
  // About 150 evaluations, the peak calibration's reruns included.
  const std::vector<std::string> small{"--max-evals", "20", "--restarts", "1"};
  const pid_t whole = StartLongTune(root / "whole", small);
  ASSERT_EQ(ExitCode(whole), 0);
  const pid_t pid = StartLongTune(root / "killed", small);
  ASSERT_GE(pid, 0);
  WaitForRecords(root / "killed", 10);  // then the hard way
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_FALSE(fs::exists(root / "killed" / "gains.yaml"));
  std::vector<std::string> resume = small;
  resume.push_back("--resume");
  ASSERT_EQ(ExitCode(StartLongTune(root / "killed", resume)), 0);
  EXPECT_EQ(ReadFile(root / "killed" / "gains.yaml"), ReadFile(root / "whole" / "gains.yaml"));
  const auto a = nlohmann::json::parse(ReadFile(root / "whole" / "report.json"));
  const auto b = nlohmann::json::parse(ReadFile(root / "killed" / "report.json"));
  EXPECT_EQ(a.at("evaluations"), b.at("evaluations"));
  EXPECT_EQ(a.at("results"), b.at("results"));
  fs::remove_all(root);
}

// A second signal ends the program at once, without waiting for the current evaluation or
// writing the results. (Two different signals: a second SIGTERM sent while the first is still
// pending would merge with it.) It exits 128 + whichever signal was handled second.
TEST(TuneCliSecondSignal, EndsTheProgramAtOnce) {
  const fs::path dir = fs::temp_directory_path() / ("sltune_signal2_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const pid_t pid = StartLongTune(dir);
  ASSERT_GE(pid, 0);
  WaitForRecords(dir, 20);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  const int code = ExitCode(pid);
  EXPECT_TRUE(code == 130 || code == 143) << code;
  EXPECT_FALSE(fs::exists(dir / "report.json"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sltune::test
