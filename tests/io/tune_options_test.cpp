// The one list of tune options (tune::option_fields) and what follows it: each option changed on
// its own changes the journal's fingerprint exactly when it changes the result (so --resume
// refuses a journal of other options), report.json's "optimizer" holds it with its value, and
// the problem file's optimizer section accepts it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <vector>

#include "../test_util.hpp"
#include "sltune/app/verdict.hpp"
#include "sltune/io/journal.hpp"
#include "sltune/io/tune_file.hpp"
#include "sltune/io/tune_report.hpp"
#include "sltune/tune/tuner.hpp"

namespace sltune::test {
namespace {

/// Option `k` of the list in `o` moved to another valid value.
void change_option(tune::TuneOptions& o, size_t k) {
  size_t i = 0;
  tune::option_fields(o, [&](const char*, auto& v, bool) {
    if (i++ != k) return;
    using V = std::decay_t<decltype(v)>;
    if constexpr (std::is_same_v<V, std::vector<std::string>>)
      v.push_back("nlopt:LN_COBYLA");
    else if constexpr (std::is_same_v<V, bool>)
      v = !v;
    else if constexpr (std::is_same_v<V, double>)
      v = 2 * v + 1;
    else
      v = v + 1;
  });
}

TEST(TuneOptions, EveryOptionIsInTheFingerprintTheReportAndTheReader) {
  tune::TuneProblem tp = io::load_tune_problem(source_path("tests/data/tiny_tune.yaml"));
  tp.options.max_evals = 2;
  const tune::TuneResult r = tune::tune(tp, tp.options);
  const eval::Verdict v = app::verdict(tp, r, 2);
  const std::string base = io::journal_fingerprint(tp.sim.source, tp.options);
  const std::vector<std::string> names = tune::option_names();
  ASSERT_EQ(names.size(), 12u);
  std::string section = "optimizer:\n";
  for (size_t k = 0; k < names.size(); ++k) {
    SCOPED_TRACE(names[k]);
    tune::TuneOptions o = tp.options;
    change_option(o, k);
    bool result = false;
    nlohmann::json value;
    size_t i = 0;
    tune::option_fields(o, [&](const char*, const auto& x, bool changes_result) {
      if (i++ == k) result = changes_result, value = x;
    });
    EXPECT_EQ(io::journal_fingerprint(tp.sim.source, o) != base, result);
    const auto report = nlohmann::json::parse(io::tune_report_json(tp, o, r, v));
    if (result) {
      EXPECT_EQ(report.at("optimizer").at(names[k]), value);
    } else {
      EXPECT_FALSE(report.at("optimizer").contains(names[k]));
    }
    section += "  " + names[k] + ": " +
               (names[k] == "stages" ? std::string("[nlopt:LN_COBYLA]")
                : names[k] == "per_case" ? std::string("false")
                                         : std::string("1")) +
               "\n";
  }
  // Every option is a key of the problem file's optimizer section.
  std::string text = ReadFile(source_path("tests/data/tiny_tune.yaml"));
  text = text.substr(0, text.find("optimizer:")) + section;
  EXPECT_NO_THROW(io::load_tune_problem_text(text, "every_option.yaml"));
}

}  // namespace
}  // namespace sltune::test
