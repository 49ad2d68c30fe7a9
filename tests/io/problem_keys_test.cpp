// The problem file's reference page cannot rot: every key the loader accepts (its own table,
// detail::problem_keys(), which the readers' checks use) is named on docs/problem-files.md, as
// a key of one of its YAML blocks or in backquotes; and the table is the readers' list: a key
// outside it is refused. (That every YAML block of the page loads is
// tests/python/test_docs.py's.)
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "../test_util.hpp"
#include "io/problem_yaml.hpp"
#include "sltune/error.hpp"
#include "sltune/io/tune_file.hpp"

namespace {

using namespace sltune;

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ProblemKeys, EveryKeyIsDocumented) {
  const std::string page = Read(test::source_path("docs/problem-files.md"));
  ASSERT_FALSE(page.empty());
  std::string yaml;  // the page's YAML blocks
  const std::regex block("```yaml\n([^`]*)```");
  for (std::sregex_iterator i(page.begin(), page.end(), block), end; i != end; ++i)
    yaml += (*i)[1].str();
  int keys = 0;
  for (const auto& [where, names] : io::detail::problem_keys())
    for (const std::string& key : names) {
      ++keys;
      const std::regex as_key("(^|[\\s{,\\[-])" + key + ":");
      EXPECT_TRUE(std::regex_search(yaml, as_key) || page.find("`" + key + "`") != std::string::npos)
          << "'" << key << "' (" << (where.empty() ? "top level" : where)
          << ") is not on docs/problem-files.md";
    }
  EXPECT_GT(keys, 80);
}

// The table is what the loader goes by: a top-level key outside it is refused with a message
// that names every key of the table's top level.
TEST(ProblemKeys, TheLoaderAcceptsTheTableAndNothingElse) {
  const std::string base = Read(test::source_path("tests/data/tiny_tune.yaml"));
  try {
    io::load_tune_problem_text(base + "undocumented_key: 1\n", "tiny.yaml");
    ADD_FAILURE() << "an unknown top-level key was accepted";
  } catch (const ConfigError& e) {
    for (const std::string& key : io::detail::keys(""))
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(io::load_tune_problem_text(base, "tiny.yaml"));
}

}  // namespace
