// Helpers of the end-to-end tests of the sltune program: running it with its output captured.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>

#include "../test_util.hpp"

namespace sltune::test {

// What a run of the program returned and wrote.
struct RunResult {
  int code = -1;
  std::string out, err;
};

// `s` in single quotes, for the shell.
inline std::string Quote(const std::string& s) { return "'" + s + "'"; }

// Runs `sltune ARGS` in the source folder (with the environment assignments `env`, e.g.
// "A=1 B=2"); stdout and stderr go to files in `dir`, which are read back and removed.
inline RunResult RunCli(const std::filesystem::path& dir, const std::string& args,
                        const std::string& env = "") {
  const std::filesystem::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  const std::string cmd = "cd " + Quote(SLTUNE_SOURCE_DIR) + " && " + env + " " + Quote(SLTUNE_CLI) +
                          " " + args + " >" + Quote(out.string()) + " 2>" + Quote(err.string());
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadFile(out);
  r.err = ReadFile(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

// stderr is exactly one line "PREFIX...".
inline ::testing::AssertionResult OneErrorLine(const std::string& err, const std::string& prefix) {
  if (err.empty() || err.back() != '\n' || err.find('\n') != err.size() - 1)
    return ::testing::AssertionFailure() << "stderr is not exactly one line: \"" << err << "\"";
  if (err.rfind(prefix, 0) != 0)
    return ::testing::AssertionFailure()
           << "stderr \"" << err << "\" does not start with \"" << prefix << "\"";
  return ::testing::AssertionSuccess();
}

// A fixture with a folder of its own (see TempDirTest) that runs the program.
class CliTest : public TempDirTest {
 protected:
  explicit CliTest(std::string prefix) : TempDirTest(std::move(prefix)) {}

  // Runs `sltune ARGS` in the source folder; stdout and stderr go to files in dir_.
  RunResult Run(const std::string& args, const std::string& env = "") const {
    return RunCli(dir_, args, env);
  }
};

}  // namespace sltune::test
