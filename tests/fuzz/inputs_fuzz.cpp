// libFuzzer target over every reader of user files: the simulation problem, the tuning sections,
// the gain file, the URDF and a case's trajectory CSV. Each may only return a value or throw ConfigError; anything else
// (another exception, a crash, a sanitizer report) is a finding, kept under tests/data/bad/.
// The first byte picks the reader, the rest is the file.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "sltune/error.hpp"
#include "sltune/io/gains_file.hpp"
#include "sltune/io/problem_file.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/io/urdf_file.hpp"

namespace {

// The gain-file and URDF readers take a path: the input goes to a file of this process's own.
std::string write_input(const std::string& text, const char* extension) {
  const std::string path = "/tmp/sltune_fuzz_input." + std::to_string(::getpid()) + extension;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
  return path;
}

const sltune::sim::Problem& paper_problem() {
  static const sltune::sim::Problem p =
      sltune::io::load_problem(SLTUNE_SOURCE_DIR "/problems/ppr_paper.yaml");
  return p;
}

/// A problem whose one case follows the trajectory file `csv` (the PPR robot's x, y, theta).
std::string trajectory_problem(const std::string& csv) {
  return "name: f\n"
         "plant: {model: ppr, true: {m1: 5, m2: 10, m3: 15, J3: 1.5, l: 0.5},\n"
         "        nominal: {m1: 4, m2: 8, m3: 12, J3: 1.7, l: 0.8}}\n"
         "simulation: {step: 0.05, horizon: 1}\n"
         "cases:\n"
         "  - name: c\n"
         "    reference: {file: " + csv + "}\n"
         "    gains: {k1d: 1, k2d: 2, alpha1: 1, alpha2: 0.2, alpha_d: 1, k1_0: 1, k2_0: 1}\n";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 8) {  // the seeds' selectors are the digits '0'..'4
      case 0:
        sltune::io::load_problem_text(text, "fuzz.yaml");
        break;
      case 1:
        sltune::io::load_tune_problem_text(text, "fuzz.yaml");
        break;
      case 2:
        sltune::io::load_gains(write_input(text, ".yaml"), paper_problem());
        break;
      case 4:
        sltune::io::load_problem_text(trajectory_problem(write_input(text, ".csv")), "fuzz.yaml");
        break;
      default:
        sltune::io::load_urdf(write_input(text, ".urdf"));
    }
  } catch (const sltune::ConfigError&) {
    // the one way a reader may refuse its input
  }
  return 0;
}
