// Shared fixtures of the tests: the paper's parameter tables and small helpers.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sltune/control/sl_controller.hpp"
#include "sltune/error.hpp"
#include "sltune/model/any_plant.hpp"
#include "sltune/model/ppr_robot.hpp"
#include "sltune/model/two_link_arm.hpp"

namespace sltune::test {

inline model::PprRobot ppr_table1() { return {{5, 10, 15, 1.5, 0.5}}; }  // true plant
inline model::PprRobot ppr_table2() { return {{4, 8, 12, 1.7, 0.8}}; }   // nominal model
/// m1 m2 l1 l2 lc1 lc2 I1 I2 g
inline model::TwoLinkArm arm_example() {
  return {{2.0, 1.5, 1.0, 0.8, 0.5, 0.4, 0.17, 0.08, 9.81}};
}

/// A sanitizer build, where a rollout costs 10-30x what it does in Release: tests that run whole
/// tunes take a small problem of the same shape there (and the full-size one in Release).
inline constexpr bool kSanitized = SLTUNE_SANITIZED;

inline std::string source_path(const std::string& rel) {
  return std::string(SLTUNE_SOURCE_DIR) + "/" + rel;
}

// ---------------------------------------------------------------------------------------------
// Text and positions.

// A 1-based line and column in a text.
struct Pos {
  int line = 0;
  int col = 0;
};

// "LINE:COL".
inline std::string LineCol(Pos p) { return std::to_string(p.line) + ":" + std::to_string(p.col); }

// 1-based line and column of character `skip` of the `occurrence`-th (1-based) match of `marker`.
inline Pos PositionOf(const std::string& text, const std::string& marker, size_t skip = 0,
                      int occurrence = 1) {
  size_t at = std::string::npos;
  for (int i = 0; i < occurrence; ++i) {
    at = text.find(marker, at == std::string::npos ? 0 : at + 1);
    if (at == std::string::npos) {
      ADD_FAILURE() << "marker '" << marker << "' (occurrence " << occurrence
                    << ") is not in the text";
      return {};
    }
  }
  at += skip;
  Pos p;
  p.line = 1;
  size_t line_start = 0;
  for (size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') {
      ++p.line;
      line_start = i + 1;
    }
  }
  p.col = static_cast<int>(at - line_start) + 1;
  return p;
}

// `text` with its only occurrence of `from` replaced by `to`.
inline std::string Replace(const std::string& text, const std::string& from,
                           const std::string& to) {
  const size_t at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos) {
    ADD_FAILURE() << "'" << from << "' does not occur exactly once in the text";
    return text;
  }
  std::string out = text;
  out.replace(at, from.size(), to);
  return out;
}

// `load()` throws ConfigError "FILE:LINE:COL: ..." at `where`, one line naming every phrase.
inline ::testing::AssertionResult ThrowsConfigErrorAt(const std::function<void()>& load,
                                                      const std::string& file, Pos where,
                                                      const std::vector<std::string>& phrases) {
  try {
    load();
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    const std::string prefix = file + ":" + LineCol(where) + ": ";
    if (what.rfind(prefix, 0) != 0)
      return ::testing::AssertionFailure()
             << "message \"" << what << "\" does not start with \"" << prefix << "\"";
    for (const std::string& phrase : phrases)
      if (what.find(phrase) == std::string::npos)
        return ::testing::AssertionFailure()
               << "message \"" << what << "\" does not contain \"" << phrase << "\"";
    if (what.find('\n') != std::string::npos)
      return ::testing::AssertionFailure() << "message \"" << what << "\" is not one line";
    return ::testing::AssertionSuccess();
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw something other than ConfigError: " << e.what();
  }
  return ::testing::AssertionFailure() << file << " loaded without error";
}

// `f()` throws a one-line ConfigError naming every phrase.
inline ::testing::AssertionResult ThrowsConfigError(const std::function<void()>& f,
                                                    const std::vector<std::string>& phrases) {
  try {
    f();
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    for (const std::string& phrase : phrases)
      if (what.find(phrase) == std::string::npos || what.find('\n') != std::string::npos)
        return ::testing::AssertionFailure() << "\"" << what << "\" lacks \"" << phrase << "\"";
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "no ConfigError";
}

// `check(q, qd, M, F)` at 20 random states of the tree plant `any` (positions over +-pi,
// velocities over +-2 rad/s), with its M(q) and F(q, q') = C(q, q') q' + g(q) + friction: the
// comparisons of sltune's dynamics with another engine's.
template <class Check>
void AtRandomStates(const model::AnyPlant& any, std::uint64_t seed, Check&& check) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), speed(-2, 2);
  std::visit(
      [&](const auto& plant) {
        constexpr int N = std::decay_t<decltype(plant)>::kDof;
        if constexpr (requires { plant.model->limits; }) {
          for (int trial = 0; trial < 20; ++trial) {
            Vec<double, N> q, qd;
            for (int i = 0; i < N; ++i) {
              q(i) = angle(rng);
              qd(i) = speed(rng);
            }
            Mat<double, N> M;
            Vec<double, N> F;
            plant.dynamics(plant.config(q), qd, M, F);
            check(VecX<double>(q), VecX<double>(qd), Eigen::MatrixXd(M), VecX<double>(F));
          }
        } else {
          ADD_FAILURE() << "not a tree plant";
        }
      },
      any);
}

// The lines of `text`, without their line breaks.
inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

// The fields of `line` between separators `sep`; a trailing separator ends an empty field.
inline std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) out.push_back(field);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

// ---------------------------------------------------------------------------------------------
// Numbers and designs.

// The bit pattern of `x`.
inline std::uint64_t Bits(double x) {
  std::uint64_t b = 0;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

// A design from its values in the order of Design::kNames (all kSize of them).
inline control::Design<double> MakeDesign(std::initializer_list<double> values) {
  control::Design<double> d;
  int i = 0;
  for (double v : values) d[i++] = v;
  EXPECT_EQ(i, control::Design<double>::kSize);
  return d;
}

// ---------------------------------------------------------------------------------------------
// Files and folders.

// The whole content of the file at `path` ("" if it cannot be read).
inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Writes `content` to the file at `path`, replacing it.
// Each entry k of `gradient` (d value / d design[k] at `d`) against the central difference
// quotient of `value` with a relative step of 1e-6.
template <class Value>
void ExpectGradientIsTheDifferenceQuotient(const control::Design<double>& d,
                                           const std::vector<double>& gradient, Value&& value) {
  for (int k = 0; k < control::Design<double>::kSize; ++k) {
    const double h = 1e-6 * d[k];
    control::Design<double> up = d, down = d;
    up[k] += h;
    down[k] -= h;
    const double fd = (value(up) - value(down)) / (2 * h);
    EXPECT_NEAR(gradient[k], fd, 1e-5 * std::max(1.0, std::abs(fd))) << k;
  }
}

// The lines of `text` (each with its newline).
inline std::vector<std::string> LinesWithNewline(const std::string& text) {
  std::vector<std::string> out;
  for (size_t pos = 0; pos < text.size();) {
    const size_t nl = text.find('\n', pos);
    const size_t end = nl == std::string::npos ? text.size() : nl + 1;
    out.push_back(text.substr(pos, end - pos));
    pos = end;
  }
  return out;
}

inline void WriteFile(const std::filesystem::path& path, const std::string& content) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << content;
}

// The names of the entries of folder `dir`.
inline std::set<std::string> FilesIn(const std::filesystem::path& dir) {
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    names.insert(e.path().filename().string());
  return names;
}

// A fixture with an empty folder of its own, TEMP/PREFIX<pid>_<test name>, removed afterwards.
class TempDirTest : public ::testing::Test {
 protected:
  explicit TempDirTest(std::string prefix) : prefix_(std::move(prefix)) {}

  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           (prefix_ + std::to_string(::getpid()) + "_" + info->name());
    std::filesystem::remove_all(dir_);
    ASSERT_TRUE(std::filesystem::create_directories(dir_));
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Writes `text` to the file `name` in the folder; returns its path.
  std::string Write(const std::string& name, const std::string& text) const {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path.string();
  }

  std::filesystem::path dir_;

 private:
  std::string prefix_;
};

}  // namespace sltune::test
