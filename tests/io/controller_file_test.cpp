#include "sltune/io/controller_file.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "../test_util.hpp"
#include "io/sha256.hpp"
#include "sltune/error.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/tune_file.hpp"

namespace sltune::test {
namespace {

namespace fs = std::filesystem;
using io::detail::file_sha256;
using io::detail::sha256_hex;

constexpr const char* kTinyUrdf = "tests/data/tiny_urdf_tune.yaml";

/// Where the value of the metadata entry `key` starts in a gain file's text.
Pos ValueOf(const std::string& text, const std::string& key) {
  return PositionOf(text, "\"" + key + "\": ", key.size() + 4);
}

/// coreutils' sha256sum of `path`: an implementation independent of sltune's.
std::string Sha256sum(const std::string& path) {
  FILE* p = popen(("sha256sum '" + path + "'").c_str(), "r");
  char buf[65] = {};
  const size_t n = p != nullptr ? std::fread(buf, 1, 64, p) : 0;
  if (p != nullptr) pclose(p);
  return std::string(buf, n);
}

// FIPS 180-2, appendix B: one block, two blocks, and a million a's.
TEST(Sha256, FipsVectors) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

class ControllerFile : public TempDirTest {
 protected:
  ControllerFile() : TempDirTest("sltune_controller_file_test_") {}

  // A gain file of `problem` with the case's gains for every case, as write_gains writes it.
  std::string WriteGains(const sim::Problem& problem, const std::string& name,
                         std::map<std::string, std::string> replace = {}) const {
    io::GainSet g;
    g.all = problem.cases.front().design;
    g.metadata = io::deployment_metadata(problem, {sim::Mode::kSampled});
    for (const auto& [k, v] : replace) g.metadata[k] = v;
    const std::string path = (dir_ / name).string();
    io::write_gains(path, g);
    return path;
  }
};

// Around the padding's boundaries (55, 56, 64 bytes of the last block), as files, against
// coreutils.
TEST_F(ControllerFile, FileHashIsSha256sums) {
  for (size_t n : {0, 1, 55, 56, 63, 64, 65, 119, 120, 127, 128, 1000}) {
    std::string bytes;
    for (size_t i = 0; i < n; ++i) bytes += static_cast<char>((i * 37 + 11) % 256);
    const std::string path = Write("bytes" + std::to_string(n), bytes);
    EXPECT_EQ(file_sha256(path), Sha256sum(path)) << n << " bytes";
  }
  const std::string urdf = source_path("robots/ur5e.urdf");
  EXPECT_EQ(file_sha256(urdf), Sha256sum(urdf));
}

// What the problem file sets and the URDF does not say: the step, the URDF by absolute path
// and hash, its coulomb_velocity and payload link, the two nominal overrides and the payload.
TEST_F(ControllerFile, DeploymentMetadataRecordsWhatTheProblemAddsToTheUrdf) {
  const sim::Problem p = io::load_problem(source_path(kTinyUrdf));
  const auto m = io::deployment_metadata(p, {sim::Mode::kContinuous, sim::Mode::kSampled});
  const std::string urdf =
      fs::absolute(source_path("robots/arm2.urdf")).lexically_normal().string();
  EXPECT_EQ(m.at("sample_time"), "0.01");
  EXPECT_EQ(m.at("modes"), "continuous, sampled");
  EXPECT_EQ(m.at("case_names"), "swing");
  EXPECT_EQ(m.at("urdf"), urdf);
  EXPECT_EQ(m.at("urdf_sha256"), Sha256sum(urdf));
  EXPECT_EQ(m.at("urdf_payload_link"), "tip");
  EXPECT_EQ(m.at("joints"), "q1 q2");  // the URDF's moving joints, parents first
  EXPECT_EQ(m.at("urdf_coulomb_velocity"), "0.2");
  EXPECT_EQ(m.at("urdf_gravity"), "0 0 -9.81");
  std::map<std::string, std::string> nominal;
  for (const auto& [k, v] : m)
    if (k.rfind("nominal.", 0) == 0) nominal[k] = v;
  const std::map<std::string, std::string> want{{"nominal.links.link2.mass", "1.2"},
                                                {"nominal.joints.q2.viscous", "0.05"},
                                                {"nominal.payload.mass", "0.2"},
                                                {"nominal.payload.com.x", "0.05"}};
  EXPECT_EQ(nominal, want);
  // A closed-form plant records its step and modes only.
  const auto ppr = io::deployment_metadata(io::load_problem(source_path("problems/ppr_paper.yaml")),
                                           {sim::Mode::kSampled});
  EXPECT_EQ(ppr.count("urdf"), 0u);
  EXPECT_EQ(ppr.at("modes"), "sampled");
}

TEST_F(ControllerFile, GainsFromAResultRecordTheDeployment) {
  const tune::TuneProblem tp = io::load_tune_problem(source_path(kTinyUrdf));
  tune::TuneResult r;
  r.designs = {tp.sim.cases.front().design};
  r.objectives = {1.0};
  const io::GainSet g = io::gains_from_result(tp, tp.options, r);
  const auto m = io::deployment_metadata(tp.sim, tp.eval.objective.modes);
  for (const auto& [k, v] : m) EXPECT_EQ(g.metadata.at(k), v) << k;
  EXPECT_EQ(g.metadata.at("modes"), "continuous, sampled");
}

// The controller of the gain file computes the sampled rollout's u on the problem's true arm
// (payload, link masses other than the nominal model's), every bit.
TEST_F(ControllerFile, ControllerOfTheGainFileIsTheRolloutsController) {
  const sim::Problem p = io::load_problem(source_path(kTinyUrdf));
  const sim::Scenario& sc = p.cases.front();
  control::AnySampledController c = io::load_controller(WriteGains(p, "gains.yaml"));
  EXPECT_EQ(c.dof(), 2);
  EXPECT_EQ(c.sample_time(), p.settings.step);
  control::SampledController direct(sc.design, p.settings.step,
                                    std::get<model::UrdfRobot2>(p.nominal));
  sim::Trace trace(2, 0);
  const sim::RolloutResult<double> res =
      sim::simulate(p, sc, sc.design, sim::Mode::kSampled, &trace);
  ASSERT_FALSE(res.diverged);
  ASSERT_EQ(trace.used, p.settings.steps + 1);
  int differ = 0;
  for (int k = 0; k < trace.used; ++k) {
    const auto row = trace.rows.row(k);
    Vec<double, 2> q, qd, r, rd, rdd;
    for (int i = 0; i < 2; ++i) {
      q(i) = row(1 + i);
      qd(i) = row(3 + i);
      sc.reference[i].eval(k * p.settings.step, r(i), rd(i), rdd(i));
    }
    const Vec<double, 2> want = direct.step(q, qd, r, rd, rdd);
    const VecX<double> u =
        c.step({q.data(), 2}, {qd.data(), 2}, {r.data(), 2}, {rd.data(), 2}, {rdd.data(), 2});
    for (int i = 0; i < 2; ++i) {
      differ += Bits(u(i)) != Bits(row(7 + i));
      EXPECT_EQ(Bits(u(i)), Bits(want(i)));
    }
  }
  EXPECT_EQ(differ, 0) << "samples whose u is not the rollout's";
}

// A URDF of other bytes (here one comment more) is another robot as far as the gains know.
TEST_F(ControllerFile, AUrdfOfAnotherHashIsRefused) {
  const sim::Problem p = io::load_problem(source_path(kTinyUrdf));
  const std::string gains = WriteGains(p, "gains.yaml");
  const std::string urdf = source_path("robots/arm2.urdf");
  const std::string copy = Write("arm2.urdf", ReadFile(urdf) + "<!-- edited -->\n");
  const std::string recorded = Sha256sum(urdf), other = Sha256sum(copy);
  ASSERT_NE(recorded, other);
  try {
    io::load_controller(gains, "", copy);
    ADD_FAILURE() << "a URDF of another hash was taken";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.rfind(gains + ":", 0), 0u) << what;
    for (const std::string& s :
         {copy, recorded, other, fs::absolute(urdf).lexically_normal().string()})
      EXPECT_NE(what.find(s), std::string::npos) << s << " not in: " << what;
  }
  // The same bytes under another name are the same robot.
  const std::string same = Write("same.urdf", ReadFile(urdf));
  EXPECT_EQ(io::load_controller(gains, "", same).dof(), 2);
  // A recorded hash that is not the file's: the same refusal at the hash's line.
  const std::string wrong = WriteGains(p, "wrong.yaml", {{"urdf_sha256", std::string(64, '0')}});
  EXPECT_TRUE(ThrowsConfigErrorAt(
      [&] { io::load_controller(wrong); }, wrong, ValueOf(ReadFile(wrong), "urdf_sha256"),
      {"has SHA-256 " + recorded, "not the recorded " + std::string(64, '0')}));
}

TEST_F(ControllerFile, ARelativeUrdfIsBesideTheGainFile) {
  const sim::Problem p = io::load_problem(source_path(kTinyUrdf));
  Write("arm2.urdf", ReadFile(source_path("robots/arm2.urdf")));
  const std::string gains = WriteGains(p, "gains.yaml", {{"urdf", "arm2.urdf"}});
  EXPECT_EQ(io::load_controller(gains).dof(), 2);
}

// A gain file copied to the robot with its URDF beside it, the recorded absolute path gone.
TEST_F(ControllerFile, ACopiedGainFileFindsItsUrdfBesideIt) {
  const sim::Problem p = io::load_problem(source_path(kTinyUrdf));
  fs::create_directory(dir_ / "robot");
  fs::copy_file(source_path("robots/arm2.urdf"), dir_ / "robot" / "arm2.urdf");
  const std::string gone = (dir_ / "tuned_here" / "arm2.urdf").string();
  WriteGains(p, "robot/gains.yaml", {{"urdf", gone}});
  EXPECT_EQ(io::load_controller((dir_ / "robot" / "gains.yaml").string()).dof(), 2);
  // Another file of that name is refused by its hash, as any other URDF.
  fs::create_directory(dir_ / "other");
  Write("other/arm2.urdf", ReadFile(source_path("robots/arm2.urdf")) + "<!-- edited -->\n");
  const std::string other = WriteGains(p, "other/gains.yaml", {{"urdf", gone}});
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_controller(other); }, other,
                                  ValueOf(ReadFile(other), "urdf_sha256"),
                                  {"not the recorded", "of " + gone}));
}

TEST_F(ControllerFile, WhatCannotMakeAControllerIsRefusedInOneLine) {
  const sim::Problem p = io::load_problem(source_path(kTinyUrdf));
  const std::string ppr =
      WriteGains(io::load_problem(source_path("problems/ppr_paper.yaml")), "ppr.yaml");
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_controller(ppr); }, ppr,
                                  PositionOf(ReadFile(ppr), "\"case_names\""),  // the mapping's
                                  {"missing key 'urdf'", "URDF problem"}));
  const std::string plain = Write("plain.yaml",
                                  "node:\n  ros__parameters:\n    k1d: 1.0\n    "
                                  "k2d: 1.0\n    alpha1: 0.0\n    alpha2: 0.0\n"
                                  "    alpha_d: 0.0\n    k1_0: 1.0\n    k2_0: 1.0\n");
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_controller(plain); }, plain, {3, 5},
                                  {"missing key 'sltune'", "sltune.sample_time"}));
  const std::string gains = WriteGains(p, "gains.yaml");
  try {
    io::load_controller(gains, "swnig");
    ADD_FAILURE() << "an unknown case was taken";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              gains + ": no case 'swnig' (did you mean 'swing'?); expected one of swing");
  }
  const std::string unknown = WriteGains(p, "unknown.yaml", {{"nominal.links.link9.mass", "1"}});
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_controller(unknown); }, unknown,
                                  ValueOf(ReadFile(unknown), "nominal.links.link9.mass"),
                                  {"'links.link9.mass' is not a parameter of"}));
  const std::string negative = WriteGains(p, "negative.yaml", {{"nominal.links.link2.mass", "-1"}});
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_controller(negative); }, negative,
                                  ValueOf(ReadFile(negative), "nominal.links.link2.mass"),
                                  {"expected a positive value for the links.link2.mass"}));
  const std::string step = WriteGains(p, "step.yaml", {{"sample_time", "fast"}});
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_controller(step); }, step,
                                  ValueOf(ReadFile(step), "sample_time"),
                                  {"expected 1 finite number, got 'fast'"}));
  const std::string gone = WriteGains(p, "gone.yaml", {{"urdf", (dir_ / "none.urdf").string()}});
  EXPECT_TRUE(ThrowsConfigErrorAt([&] { io::load_controller(gone); }, gone,
                                  ValueOf(ReadFile(gone), "urdf"),
                                  {"no URDF file " + (dir_ / "none.urdf").string()}));
}

TEST(NodeName, RosRulesAreKept) {
  for (const std::string& ok :
       std::vector<std::string>{"sl_controller", "A1_b", "_x", std::string(255, 'n')})
    EXPECT_NO_THROW(io::check_node_name(ok, "--node-name")) << ok;
  for (const std::string& bad : std::vector<std::string>{"", "1arm", "my-node", "a b", "ns/node",
                                                         "n\xc3\xa4", std::string(256, 'n')}) {
    try {
      io::check_node_name(bad, "--node-name");
      ADD_FAILURE() << "'" << bad << "' was taken";
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()), "--node-name: '" + bad +
                                           "' is not a ROS 2 node name; expected letters, digits "
                                           "and underscores (at most 255), not starting with a "
                                           "digit");
    }
  }
}

}  // namespace
}  // namespace sltune::test
