// End-to-end tests of the sltune program: exit codes (0 ok, 1 a check failed, 2 bad input),
// the files `simulate` writes and the one-line FILE:LINE:COL message for bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "../sim/wrist.hpp"
#include "cli_util.hpp"
#include "sltune/control/sl_controller.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/io/problem_file.hpp"

namespace sltune::test {
namespace {

namespace fs = std::filesystem;
using Design = sltune::control::Design<double>;

constexpr const char* kPaper = "problems/ppr_paper.yaml";  // relative to SLTUNE_SOURCE_DIR

// "LINE:COL" of character `skip` of the first match of `marker` in `text`.
std::string LineColOf(const std::string& text, const std::string& marker, size_t skip = 0) {
  return LineCol(PositionOf(text, marker, skip));
}

// Condition (21) written out here: (k2 + ad)(k1 + ad k2d) - k1d ad at k1 = k1_0, k2 = k2_0.
double Margin21(const Design& d) {
  return (d.k2_0 + d.alpha_d) * (d.k1_0 + d.alpha_d * d.k2d) - d.k1d * d.alpha_d;
}

class Cli : public CliTest {
 protected:
  Cli() : CliTest("sltune_cli_test_") {}

  // Runs `sltune simulate PAPER OPTIONS --out OUT`.
  RunResult SimulatePaper(const fs::path& out, const std::string& options = "") const {
    return Run(std::string("simulate ") + kPaper + options + " --out " + Quote(out.string()));
  }

  // Runs `sltune check PAPER`, with `--gains GAINS` unless `gains` is empty.
  RunResult CheckPaper(const std::string& gains = "") const {
    return Run(std::string("check ") + kPaper + (gains.empty() ? "" : " --gains " + Quote(gains)));
  }

  static sltune::sim::Problem Paper() {
    return sltune::io::load_problem(SLTUNE_SOURCE_DIR "/problems/ppr_paper.yaml");
  }
};

TEST_F(Cli, SimulatePaperWritesEveryCase) {
  const fs::path out = dir_ / "out";
  const RunResult r = SimulatePaper(out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(FilesIn(out),
            (std::set<std::string>{"case_I.csv", "case_II.csv", "case_III.csv", "summary.json"}));

  const sltune::sim::Problem paper = Paper();
  const std::string header =
      "t,q:x,q:y,q:theta,qdot:x,qdot:y,qdot:theta,ref:x,ref:y,ref:theta,u:x,u:y,u:theta,k1,k2,"
      "dhat:x,dhat:y,dhat:theta";
  const size_t columns = Split(header, ',').size();
  for (const char* name : {"case_I", "case_II", "case_III"}) {
    SCOPED_TRACE(name);
    const std::vector<std::string> lines = Lines(ReadFile(out / (std::string(name) + ".csv")));
    ASSERT_FALSE(lines.empty());
    EXPECT_EQ(lines[0], header);
    ASSERT_EQ(lines.size(), 1u + 1401u);  // the header and samples t = 0, 0.05, ..., 70
    const auto& scenario = paper.cases[paper.find_case(name)];
    for (size_t i = 1; i < lines.size(); ++i) {
      const std::vector<std::string> f = Split(lines[i], ',');
      ASSERT_EQ(f.size(), columns) << "row " << i;
      const double t = std::stod(f[0]);
      ASSERT_NEAR(t, 0.05 * static_cast<double>(i - 1), 1e-9) << "row " << i;
      // The reference columns are the problem's reference at t.
      for (int c = 0; c < 3; ++c) {
        double ref = 0, rd = 0, rdd = 0;
        scenario.reference[c].eval(t, ref, rd, rdd);
        ASSERT_NEAR(std::stod(f[7 + c]), ref, 1e-12) << "row " << i << " ref " << c;
      }
    }
    const std::vector<std::string> first = Split(lines[1], ',');
    EXPECT_EQ(std::stod(first[0]), 0.0);
    for (int c = 1; c <= 6; ++c) EXPECT_EQ(std::stod(first[c]), 0.0) << "initial state " << c;
    EXPECT_EQ(std::stod(first[13]), scenario.design.k1_0);
    EXPECT_EQ(std::stod(first[14]), scenario.design.k2_0);
    EXPECT_NEAR(std::stod(Split(lines.back(), ',')[0]), 70.0, 1e-9);
  }

  const nlohmann::json summary = nlohmann::json::parse(ReadFile(out / "summary.json"));
  ASSERT_EQ(summary.at("cases").size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const auto& c = summary.at("cases")[i];
    EXPECT_EQ(c.at("case"), paper.cases[i].name);
    EXPECT_EQ(c.at("mode"), "continuous");
    for (int k = 0; k < Design::kSize; ++k)
      EXPECT_EQ(c.at("gains").at(std::string(Design::kNames[k])).get<double>(),
                paper.cases[i].design[k]);
  }
}

TEST_F(Cli, SimulateOneCase) {
  const fs::path out = dir_ / "out";
  const RunResult r = SimulatePaper(out, " --case case_II");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(FilesIn(out), (std::set<std::string>{"case_II.csv", "summary.json"}));
  const nlohmann::json summary = nlohmann::json::parse(ReadFile(out / "summary.json"));
  ASSERT_EQ(summary.at("cases").size(), 1u);
  EXPECT_EQ(summary.at("cases")[0].at("case"), "case_II");
}

TEST_F(Cli, SimulateSampledMode) {
  const fs::path out = dir_ / "out";
  const RunResult r = SimulatePaper(out, " --case case_I --mode sampled");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json summary = nlohmann::json::parse(ReadFile(out / "summary.json"));
  ASSERT_EQ(summary.at("cases").size(), 1u);
  EXPECT_EQ(summary.at("cases")[0].at("mode"), "sampled");
}

// The UR5e's tasks from the command line: the waypoint pick-and-place and the recorded weld path
// run, each run's RK4 steps per sample in summary.json (auto: one, the arm has its motors'
// inertia); a fixed count too small for a stiff wrist is one warning line on stderr.
TEST_F(Cli, SimulateTaskReferencesAndSubsteps) {
  const fs::path out = dir_ / "out";
  const RunResult r = Run("simulate " + Quote(sltune::test::source_path("problems/ur5e_task.yaml")) +
                          " --mode sampled --out " + Quote(out.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(FilesIn(out), (std::set<std::string>{"pick_place.csv", "weld.csv", "summary.json"}));
  const nlohmann::json summary = nlohmann::json::parse(ReadFile(out / "summary.json"));
  for (const auto& c : summary.at("cases")) {
    EXPECT_FALSE(c.at("diverged").get<bool>()) << c.at("case");
    EXPECT_EQ(c.at("substeps").get<int>(), 1) << c.at("case");
  }
  const std::string urdf = (dir_ / "wrist.urdf").string();
  WriteFile(urdf, sltune::test::WristUrdf());
  const std::string problem = (dir_ / "wrist.yaml").string();
  WriteFile(problem, sltune::test::WristProblem(urdf, "1"));
  const RunResult w = Run("simulate " + Quote(problem) + " --out " + Quote((dir_ / "w").string()));
  EXPECT_EQ(w.code, 0) << w.err;
  EXPECT_EQ(std::count(w.err.begin(), w.err.end(), '\n'), 1) << w.err;
  EXPECT_NE(w.err.find(problem + ":3:"), std::string::npos) << w.err;
  EXPECT_NE(w.err.find("warning: simulation.substeps: 1 RK4 steps per sample are too few"),
            std::string::npos)
      << w.err;
  EXPECT_NE(w.out.find("DIVERGED"), std::string::npos) << "one step: RK4 blows up";
}

TEST_F(Cli, BadProblemFileIsOneLineAndExitCode2) {
  const std::string text = ReadFile(fs::path(SLTUNE_SOURCE_DIR) / kPaper);
  const size_t at = text.find("step: 0.05");
  ASSERT_NE(at, std::string::npos);
  std::string bad = text;
  bad.replace(at, 10, "step: -0.05");
  const std::string path = Write("bad.yaml", bad);
  const fs::path out = dir_ / "out";
  const RunResult r = Run("simulate " + Quote(path) + " --out " + Quote(out.string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(OneErrorLine(r.err, path + ":" + LineColOf(bad, "-0.05") + ": "));
  EXPECT_NE(r.err.find("expected a positive number"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cli, MissingProblemFileExitCode2) {
  const fs::path out = dir_ / "out";
  const std::string path = (dir_ / "absent.yaml").string();
  const RunResult r = Run("simulate " + Quote(path) + " --out " + Quote(out.string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(OneErrorLine(r.err, path + ": "));
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cli, UnknownCaseExitCode2) {
  const fs::path out = dir_ / "out";
  const RunResult r = SimulatePaper(out, " --case case_IV");
  EXPECT_EQ(r.code, 2);
  // The name came from the command line, not from the problem file.
  EXPECT_TRUE(OneErrorLine(r.err, "--case: no case 'case_IV'")) << r.err;
  EXPECT_NE(r.err.find("did you mean"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("expected one of case_I, case_II, case_III"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(kPaper), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cli, RepeatedCaseExitCode2) {
  const fs::path out = dir_ / "out";
  const RunResult r = SimulatePaper(out, " --case case_II --case case_II");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(OneErrorLine(r.err, "--case: case 'case_II' is named twice")) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cli, UnknownModeExitCode2) {
  const fs::path out = dir_ / "out";
  const RunResult r = SimulatePaper(out, " --mode bogus");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("bogus"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cli, CheckPaperProblemPasses) {
  // The paper's gains satisfy condition (21) in every case.
  for (const auto& c : Paper().cases) EXPECT_GT(Margin21(c.design), 0) << c.name;
  const RunResult r = CheckPaper();
  EXPECT_EQ(r.code, 0) << r.out << r.err;
}

TEST_F(Cli, CheckFailsWhenConditionFails) {
  sltune::io::GainSet g;
  // A large k1d with a large alpha_d: (1 + 10)(1 + 10 * 1) = 121 < 100 * 10.
  g.all = MakeDesign({100.0, 1.0, 0.5, 0.5, 10.0, 1.0, 1.0});
  ASSERT_LT(Margin21(*g.all), 0);
  EXPECT_EQ(sltune::control::condition21_margin(*g.all, g.all->k1_0, g.all->k2_0),
            Margin21(*g.all));
  const std::string path = (dir_ / "gains.yaml").string();
  sltune::io::write_gains(path, g);
  const RunResult r = CheckPaper(path);
  EXPECT_EQ(r.code, 1) << r.out << r.err;
}

TEST_F(Cli, CheckFailsWhenOneCaseFails) {
  sltune::io::GainSet g;
  g.all = MakeDesign({1.0, 2.0, 0.5, 0.5, 1.0, 1.0, 1.0});
  g.per_case["case_III"] = MakeDesign({50.0, 0.5, 0.5, 0.5, 20.0, 0.5, 0.5});
  ASSERT_GT(Margin21(*g.all), 0);
  ASSERT_LT(Margin21(g.per_case["case_III"]), 0);
  const std::string path = (dir_ / "gains.yaml").string();
  sltune::io::write_gains(path, g);
  EXPECT_EQ(CheckPaper(path).code, 1);
  // The same file without the failing case passes.
  g.per_case.clear();
  sltune::io::write_gains(path, g);
  EXPECT_EQ(CheckPaper(path).code, 0);
}

TEST_F(Cli, SimulateUsesGainFile) {
  sltune::io::GainSet g;
  g.all = MakeDesign({1.0, 1.5, 0.1, 1 / 3.0, 1.25, 2.0, 3.0});
  g.per_case["case_III"] = MakeDesign({0.7, 2.0, 0.2, 0.1, 1.5, 1.0, 1e-7});
  const std::string path = (dir_ / "gains.yaml").string();
  sltune::io::write_gains(path, g);
  const fs::path out = dir_ / "out";
  const RunResult r = SimulatePaper(out, " --gains " + Quote(path));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json summary = nlohmann::json::parse(ReadFile(out / "summary.json"));
  ASSERT_EQ(summary.at("cases").size(), 3u);
  for (const auto& c : summary.at("cases")) {
    const std::string name = c.at("case");
    const Design& want = *g.for_case(name);
    for (int k = 0; k < Design::kSize; ++k)
      EXPECT_EQ(c.at("gains").at(std::string(Design::kNames[k])).get<double>(), want[k])
          << name << " " << Design::kNames[k];
  }
  // The trace starts from the file's initial gains.
  const auto row = Split(Lines(ReadFile(out / "case_III.csv")).at(1), ',');
  EXPECT_EQ(std::stod(row.at(13)), 1.0);
  EXPECT_EQ(std::stod(row.at(14)), 1e-7);
}

TEST_F(Cli, BadGainFileIsOneLineAndExitCode2) {
  const std::string text =
      "sl_controller:\n  ros__parameters:\n    k1d: 1.0\n    k2d: 2.0\n    alpha1: 0.5\n"
      "    alpha2: 0.25\n    alpha_d: -1.0\n    k1_0: 1.0\n    k2_0: 1.5\n";
  const std::string path = Write("gains.yaml", text);
  const fs::path out = dir_ / "out";
  const RunResult r = SimulatePaper(out, " --gains " + Quote(path));
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(OneErrorLine(r.err, path + ":" + LineColOf(text, "-1.0") + ": "));
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(CheckPaper(path).code, 2);
}

TEST_F(Cli, GainFileWithListMetadataExitCode2) {
  const std::string text =
      "sl_controller:\n  ros__parameters:\n    k1d: 1.0\n    k2d: 2.0\n    alpha1: 0.5\n"
      "    alpha2: 0.25\n    alpha_d: 1.0\n    k1_0: 1.0\n    k2_0: 1.5\n    sltune: [a, b]\n";
  const std::string path = Write("gains.yaml", text);
  const RunResult r = CheckPaper(path);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(OneErrorLine(r.err, path + ":" + LineColOf(text, "[a, b]") + ": "));
}

TEST_F(Cli, NoSubcommandExitCode2) {
  EXPECT_EQ(Run("").code, 2);
  EXPECT_EQ(Run("simulate").code, 2);  // no problem, no --out
}

}  // namespace
}  // namespace sltune::test
