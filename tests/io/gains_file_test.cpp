#include "sltune/io/gains_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "sltune/error.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::test {
namespace {

using Design = sltune::control::Design<double>;

// A valid PPR problem with two cases, wave and hold.
constexpr const char* kProblem = R"(name: two_cases
plant:
  model: ppr
  true:    {m1: 5, m2: 10, m3: 15, J3: 1.5, l: 0.5}
  nominal: {m1: 4, m2: 8, m3: 12, J3: 1.7, l: 0.8}
simulation: {step: 0.05, horizon: 70}
cases:
  - name: wave
    reference:
      x: {cos: {amplitude: 1, omega: 1}}
      y: {sin: {amplitude: 1, omega: 0.25}}
      theta: {unit: deg, cos: {amplitude: 45, omega: 0.5}}
    gains: {k1d: 1, k2d: 2, alpha1: 10.5, alpha2: 0.2, alpha_d: 10.5, k1_0: 1, k2_0: 1}
  - name: hold
    reference:
      x: {constant: 1}
      y: {constant: 2}
      theta: {unit: deg, constant: 90}
    gains: {k1d: 1, k2d: 1.2, alpha1: 1.5, alpha2: 0.2, alpha_d: 1.5, k1_0: 1, k2_0: 1}
)";

// A valid gain file for kProblem: one design for all cases and one of hold's own.
constexpr const char* kGains = R"(# hand-written gains
sl_controller:
  ros__parameters:
    k1d: 1.0
    k2d: 2.0
    alpha1: 0.5
    alpha2: 0.25
    alpha_d: 1.0
    k1_0: 1.0
    k2_0: 1.5
    cases:
      hold:
        k1d: 3.0
        k2d: 4.0
        alpha1: 0.0
        alpha2: 0.125
        alpha_d: 2.0
        k1_0: 5.0
        k2_0: 6.0
    sltune:
      objective: "ise"
)";

void ExpectSameBits(const Design& got, const Design& want) {
  for (int i = 0; i < Design::kSize; ++i)
    EXPECT_EQ(Bits(got[i]), Bits(want[i]))
        << Design::kNames[i] << ": got " << got[i] << ", want " << want[i];
}

class GainsFile : public TempDirTest {
 protected:
  GainsFile() : TempDirTest("sltune_gains_test_") {}

  void SetUp() override {
    TempDirTest::SetUp();
    if (HasFatalFailure()) return;
    problem_ = sltune::io::load_problem_text(kProblem, "problem.yaml");
  }

  // Loading `text` as a gain file throws ConfigError "PATH:LINE:COL: ..." naming `phrases`.
  ::testing::AssertionResult FailsAt(const std::string& text, Pos where,
                                     const std::vector<std::string>& phrases) const {
    const std::string path = Write("bad_gains.yaml", text);
    return ThrowsConfigErrorAt([&] { sltune::io::load_gains(path, problem_); }, path, where,
                               phrases);
  }

  sltune::sim::Problem problem_;
};

// ---------------------------------------------------------------------------------------------
// Writing and reading back.

TEST_F(GainsFile, RoundTripIsBitwiseExact) {
  sltune::io::GainSet g;
  g.node = "my_controller";
  // Gains > 0, learning rates >= 0; values chosen to need all 17 significant digits, to be
  // whole numbers (which ROS 2 would read as integers if written as "7"), tiny or huge.
  g.all = MakeDesign({0.1, 1 / 3.0, 1e-7, 0.0, 7.0, 1e22, std::nextafter(1.0, 2.0)});
  g.per_case["hold"] =
      MakeDesign({M_PI, std::sqrt(2.0), 1e-300, 2.5, 1e5 / 3, 123456789.0, 0.30000000000000004});
  g.metadata["objective"] = "ise";
  g.metadata["note"] = "a \"quoted\" \\ value: # not a comment";
  g.metadata["when"] = "2024-01-01T00:00:00Z";
  const std::string path = (dir_ / "gains.yaml").string();
  sltune::io::write_gains(path, g);

  const sltune::io::GainSet back = sltune::io::load_gains(path, problem_);
  EXPECT_EQ(back.node, g.node);
  ASSERT_TRUE(back.all.has_value());
  ExpectSameBits(*back.all, *g.all);
  ASSERT_EQ(back.per_case.size(), 1u);
  ASSERT_EQ(back.per_case.count("hold"), 1u);
  ExpectSameBits(back.per_case.at("hold"), g.per_case.at("hold"));
  EXPECT_EQ(back.metadata, g.metadata);

  // The folder holds the file and nothing else (no temporary left behind).
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir_))
    names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"gains.yaml"});
}

TEST_F(GainsFile, EveryWrittenNumberIsADouble) {
  sltune::io::GainSet g;
  g.all = MakeDesign({1.0, 2.0, 0.0, 10.0, 100.0, 1e22, 1e-7});
  g.per_case["wave"] = MakeDesign({3.0, 1e20, 5.0, 0.0, 12345678901234.0, 1.0, 2.0});
  g.metadata["iterations"] = "12";
  const std::string path = (dir_ / "gains.yaml").string();
  sltune::io::write_gains(path, g);

  // Every `key: value` line whose value is not quoted text nor a nested mapping is a number;
  // ROS 2 reads a number without a decimal point or exponent as an integer.
  std::istringstream lines(ReadFile(path));
  std::string line;
  int numbers = 0;
  while (std::getline(lines, line)) {
    const size_t first = line.find_first_not_of(' ');
    if (first == std::string::npos || line[first] == '#') continue;
    const size_t colon = line.find(": ");
    if (colon == std::string::npos) continue;
    const std::string value = line.substr(colon + 2);
    if (value.empty() || value[0] == '"') continue;
    ++numbers;
    EXPECT_NE(value.find_first_of(".eE"), std::string::npos) << "integer-looking: " << line;
    size_t used = 0;
    EXPECT_NO_THROW(std::stod(value, &used)) << line;
    EXPECT_EQ(used, value.size()) << line;
  }
  EXPECT_EQ(numbers, 2 * Design::kSize);
  // And the metadata, though it looks like a number, stays text.
  EXPECT_EQ(sltune::io::load_gains(path, problem_).metadata.at("iterations"), "12");
}

TEST_F(GainsFile, MetadataWithLineBreakRoundTrips) {
  sltune::io::GainSet g;
  g.all = MakeDesign({1.0, 2.0, 0.5, 0.25, 1.0, 1.0, 1.5});
  g.metadata["command"] = "line one\nline two\ttabbed";
  const std::string path = (dir_ / "gains.yaml").string();
  sltune::io::write_gains(path, g);
  EXPECT_EQ(sltune::io::load_gains(path, problem_).metadata, g.metadata);
}

TEST_F(GainsFile, HandWrittenFileLoadsAndApplies) {
  const std::string path = Write("gains.yaml", kGains);
  const sltune::io::GainSet g = sltune::io::load_gains(path, problem_);
  EXPECT_EQ(g.node, "sl_controller");
  ASSERT_TRUE(g.all.has_value());
  ExpectSameBits(*g.all, MakeDesign({1.0, 2.0, 0.5, 0.25, 1.0, 1.0, 1.5}));
  const Design hold = MakeDesign({3.0, 4.0, 0.0, 0.125, 2.0, 5.0, 6.0});
  ASSERT_EQ(g.per_case.count("hold"), 1u);
  ExpectSameBits(g.per_case.at("hold"), hold);
  EXPECT_EQ(g.metadata.at("objective"), "ise");
  EXPECT_EQ(g.for_case("wave"), &*g.all);
  EXPECT_EQ(g.for_case("hold"), &g.per_case.at("hold"));

  sltune::sim::Problem p = problem_;
  sltune::io::apply_gains(p, g);
  ExpectSameBits(p.cases[0].design, *g.all);
  ExpectSameBits(p.cases[1].design, hold);
}

TEST_F(GainsFile, PerCaseDesignsAloneCoverEveryCase) {
  sltune::io::GainSet g;
  g.per_case["wave"] = MakeDesign({1.0, 2.0, 0.5, 0.25, 1.0, 1.0, 1.5});
  g.per_case["hold"] = MakeDesign({2.0, 3.0, 0.5, 0.25, 1.0, 1.0, 1.5});
  const std::string path = (dir_ / "gains.yaml").string();
  sltune::io::write_gains(path, g);
  const sltune::io::GainSet back = sltune::io::load_gains(path, problem_);
  EXPECT_FALSE(back.all.has_value());
  ASSERT_EQ(back.per_case.size(), 2u);
  ExpectSameBits(back.per_case.at("wave"), g.per_case.at("wave"));
  ExpectSameBits(back.per_case.at("hold"), g.per_case.at("hold"));
  EXPECT_EQ(back.for_case("nope"), nullptr);
}

// Whatever a user writes in a problem's name, description or case names comes back as written:
// quotes, backslashes, colons, '#', line breaks, tabs and non-ASCII text.
TEST_F(GainsFile, TextFromTheProblemComesOutAsValidYaml) {
  const std::string name = "a \"quoted\" name: # not a comment\\ ±40 % θ";
  const std::string description = "line one: x\n  line two # two\tand a 'quote' — ü";
  const std::string hold = "h:o#l\"d'";
  std::string text = Replace(kProblem, "name: two_cases",
                             R"(name: "a \"quoted\" name: # not a comment\\ ±40 % θ")" "\n"
                             R"(description: "line one: x\n  line two # two\tand a 'quote' — ü")");
  text = Replace(text, "  - name: hold", R"(  - name: 'h:o#l"d''')");
  const sltune::tune::TuneProblem p = sltune::io::load_tune_problem_text(text, "odd.yaml");
  ASSERT_EQ(p.sim.name, name);
  ASSERT_EQ(p.description, description);
  ASSERT_EQ(p.sim.cases[1].name, hold);

  sltune::tune::TuneOptions o;
  o.per_case = true;
  sltune::tune::TuneResult r;
  r.case_names = {"wave", hold};
  r.designs = {MakeDesign({1.0, 2.0, 0.5, 0.25, 1.0, 1.0, 1.5}),
               MakeDesign({2.0, 3.0, 0.5, 0.25, 1.0, 1.0, 1.5})};
  r.objectives = {0.5, 0.25};
  r.evaluations.resize(2);
  const std::string path = (dir_ / "gains.yaml").string();
  sltune::io::write_gains(path, sltune::io::gains_from_result(p, o, r));

  const sltune::io::GainSet back = sltune::io::load_gains(path, p.sim);
  EXPECT_EQ(back.metadata.at("problem"), name);
  EXPECT_EQ(back.metadata.at("description"), description);
  ASSERT_EQ(back.per_case.count(hold), 1u);
  ExpectSameBits(back.per_case.at(hold), r.designs[1]);
  ExpectSameBits(back.per_case.at("wave"), r.designs[0]);
  // One line per metadata entry: a line break in a text never starts a line of its own.
  std::istringstream lines(ReadFile(path));
  int metadata_lines = 0;
  bool in_metadata = false;
  for (std::string line; std::getline(lines, line);) {
    if (in_metadata) {
      EXPECT_EQ(line.rfind("      \"", 0), 0u) << line;
    }
    metadata_lines += in_metadata;
    in_metadata = in_metadata || line == "    sltune:";
  }
  EXPECT_EQ(metadata_lines, static_cast<int>(back.metadata.size()));
}

TEST_F(GainsFile, WriteIntoMissingFolderIsAnIoErrorNamingThePathAndTheCause) {
  sltune::io::GainSet g;
  g.all = MakeDesign({1.0, 2.0, 0.5, 0.25, 1.0, 1.0, 1.5});
  const std::string path = (dir_ / "no_such_folder" / "gains.yaml").string();
  try {
    sltune::io::write_gains(path, g);
    ADD_FAILURE() << "wrote into a missing folder";
  } catch (const sltune::IoError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot create file: No such file or directory");
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ / "no_such_folder"));
}

// ---------------------------------------------------------------------------------------------
// Bad gain files: one mistake each, reported as PATH:LINE:COL.

TEST_F(GainsFile, BaseGainFileIsValid) {
  EXPECT_NO_THROW(sltune::io::load_gains(Write("gains.yaml", kGains), problem_));
}

TEST_F(GainsFile, TwoNodes) {
  const std::string text = std::string(kGains) + "other_node:\n  ros__parameters: {}\n";
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "sl_controller"),
                      {"expected a ROS 2 parameters file with one node"}));
}

TEST_F(GainsFile, ListInsteadOfNode) {
  const std::string text = "# gains\n- k1d: 1.0\n- k2d: 2.0\n";
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "- k1d"), {"with one node"}));
}

TEST_F(GainsFile, EmptyFile) {
  const std::string path = Write("empty.yaml", "");
  try {
    sltune::io::load_gains(path, problem_);
    ADD_FAILURE() << "an empty gain file loaded";
  } catch (const sltune::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ":", 0), 0u) << what;
    EXPECT_NE(what.find("with one node"), std::string::npos) << what;
  }
}

TEST_F(GainsFile, MissingFile) {
  const std::string path = (dir_ / "absent.yaml").string();
  try {
    sltune::io::load_gains(path, problem_);
    ADD_FAILURE() << "a missing gain file loaded";
  } catch (const sltune::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
    EXPECT_NE(what.find("cannot open"), std::string::npos) << what;
  }
}

TEST_F(GainsFile, MissingRosParameters) {
  const std::string text = "sl_controller: {}\n";
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "{}"), {"missing key 'ros__parameters'"}));
}

TEST_F(GainsFile, MisnamedRosParameters) {
  const std::string text = Replace(kGains, "  ros__parameters:", "  parameters:");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "parameters:"),
                      {"unknown key 'parameters'", "expected one of ros__parameters"}));
}

TEST_F(GainsFile, UnknownKey) {
  const std::string text = Replace(kGains, "    k2d: 2.0\n", "    k2d: 2.0\n    k3d: 1.0\n");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "k3d"), {"unknown key 'k3d'"}));
}

TEST_F(GainsFile, UnknownKeyInCase) {
  const std::string text =
      Replace(kGains, "        k2d: 4.0\n", "        k2d: 4.0\n        kd: 1.0\n");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "kd: 1.0"), {"unknown key 'kd'"}));
}

TEST_F(GainsFile, DuplicateKey) {
  const std::string text = Replace(kGains, "    k2d: 2.0\n", "    k2d: 2.0\n    k1d: 9.0\n");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "k1d: 9.0"), {"duplicate key 'k1d'"}));
}

TEST_F(GainsFile, CaseNotInProblem) {
  const std::string text = Replace(kGains, "      hold:\n", "      hodl:\n");
  // Reported at the case's design (its first key), naming the problem and the near miss.
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "k1d: 3.0"),
                      {"case 'hodl' is not in problem two_cases", "did you mean 'hold'"}));
}

TEST_F(GainsFile, IncompleteDesign) {
  const std::string text = Replace(kGains, "    k2_0: 1.5\n", "");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "k1d: 1.0"), {"missing key 'k2_0'"}));
}

TEST_F(GainsFile, IncompleteCaseDesign) {
  const std::string text = Replace(kGains, "        k2_0: 6.0\n", "");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "k1d: 3.0"), {"missing key 'k2_0'"}));
}

TEST_F(GainsFile, CaseWithoutGains) {
  // Only hold has a design: wave has none.
  std::string text = kGains;
  const size_t from = text.find("    k1d: 1.0\n");
  const size_t to = text.find("    cases:\n");
  text.erase(from, to - from);
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "cases:"), {"no gains for case 'wave'"}));
}

TEST_F(GainsFile, NegativeGain) {
  const std::string text = Replace(kGains, "k1d: 1.0", "k1d: -1.0");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "-1.0"), {"expected a positive number"}));
}

TEST_F(GainsFile, ZeroInitialGain) {
  const std::string text = Replace(kGains, "k1_0: 5.0", "k1_0: 0.0");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "k1_0: 0.0", 6), {"expected a positive number"}));
}

TEST_F(GainsFile, NegativeLearningRate) {
  const std::string text = Replace(kGains, "alpha2: 0.125", "alpha2: -0.125");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "-0.125"), {"expected a number >= 0"}));
}

TEST_F(GainsFile, NanGain) {
  const std::string text = Replace(kGains, "k2d: 2.0", "k2d: .nan");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, ".nan"), {"expected a finite number"}));
}

TEST_F(GainsFile, TextGain) {
  const std::string text = Replace(kGains, "k2d: 2.0", "k2d: two");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "two"), {"expected a number"}));
}

TEST_F(GainsFile, MetadataListIsNotAMapping) {
  const std::string text =
      Replace(kGains, "    sltune:\n      objective: \"ise\"\n", "    sltune: [a, b]\n");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "[a, b]"), {"expected a mapping", "got a list"}));
}

TEST_F(GainsFile, MetadataTextIsNotAMapping) {
  const std::string text =
      Replace(kGains, "    sltune:\n      objective: \"ise\"\n", "    sltune: ise\n");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "sltune: ise", 8), {"expected a mapping"}));
}

TEST_F(GainsFile, DuplicateMetadataKey) {
  const std::string text = Replace(kGains, "      objective: \"ise\"\n",
                                   "      objective: \"ise\"\n      objective: \"rms\"\n");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, "objective: \"rms\""), {"duplicate key 'objective'"}));
}

TEST_F(GainsFile, YamlSyntaxError) {
  const std::string text = Replace(kGains, "    k2d: 2.0\n", "    k2d: 2.0: 3.0\n");
  EXPECT_TRUE(FailsAt(text, PositionOf(text, ": 3.0"), {"YAML syntax error"}));
}

}  // namespace
}  // namespace sltune::test
