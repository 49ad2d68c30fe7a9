#include "sltune/app/checks.hpp"

#include <filesystem>

#include "sltune/app/session.hpp"
#include "sltune/error.hpp"
#include "sltune/io/compare_report.hpp"
#include "sltune/io/outputs.hpp"
#include "sltune/io/verify_report.hpp"

namespace sltune::app {

std::vector<eval::LabelledGains> gain_sets(std::vector<eval::LabelledGains> sets,
                                           const sim::Problem& problem, bool paper) {
  if (paper) sets.push_back(eval::problem_gains(problem));
  for (size_t i = 0; i < sets.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (sets[i].label == sets[j].label) sets[i].label += " (" + std::to_string(i + 1) + ")";
  return sets;
}

void refuse_to_replace(const std::string& dir, const std::vector<std::string>& files,
                       const std::string& what, bool overwrite) {
  if (overwrite || dir.empty()) return;
  std::string found;
  for (const std::string& f : files)
    if (std::filesystem::exists(dir + "/" + f)) found += (found.empty() ? "" : ", ") + f;
  if (!found.empty())
    throw ConfigError(dir, "holds " + what + " (" + found + "); --overwrite replaces it");
}

CompareRun run_compare(const tune::TuneProblem& problem,
                       const std::vector<eval::LabelledGains>& sets, int threads,
                       const std::string& out, bool overwrite) {
  on_all_ranks([&] {
    if (!leader() || out.empty()) return;
    refuse_to_replace(out, {"compare.md", "compare.json"}, "a comparison", overwrite);
    io::make_output_dir(out);  // before the work, so that it fails first
  });
  CompareRun r;
  r.comparisons = eval::compare_standard(problem.sim, problem.eval, sets, threads);
  r.adoption = eval::adoption(r.comparisons, 0, problem.eval.constraints);
  const std::string verdict =
      eval::adoption_markdown(r.adoption, sets.front().label, sets.back().label);
  r.markdown = io::comparison_markdown(r.comparisons) + "\n" + verdict;
  r.summary = io::comparison_summary(r.comparisons) + "\n" + verdict;
  r.json = io::comparison_json(r.comparisons);
  on_all_ranks([&] {
    if (!leader() || out.empty()) return;
    io::write_file_atomic(out + "/compare.md", r.markdown);
    io::write_file_atomic(out + "/compare.json", r.json);
  });
  return r;
}

VerifyRun run_verify(const tune::TuneProblem& problem, const std::vector<eval::LabelledGains>& sets,
                     const eval::VerifyOptions& options, const std::string& out, bool overwrite) {
  refuse_to_replace(out, {"verify.md", "verify.json"}, "a verification", overwrite);
  if (!out.empty()) io::make_output_dir(out);  // before the work, so that it fails first
  VerifyRun r{eval::verify(problem.sim, problem.eval, sets, options), {}, {}, {}};
  r.markdown = io::verification_markdown(r.verification);
  r.summary = io::verification_summary(r.verification);
  r.json = io::verification_json(r.verification);
  if (!out.empty()) {
    io::write_file_atomic(out + "/verify.md", r.markdown);
    io::write_file_atomic(out + "/verify.json", r.json);
  }
  return r;
}

}  // namespace sltune::app
