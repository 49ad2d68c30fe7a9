// Stage::parse: finds the back-end row (backend.hpp) a stage names and lets it classify the
// algorithm.
#include "sltune/tune/stage.hpp"

#include "backend.hpp"
#include "sltune/error.hpp"

namespace sltune::tune {

std::optional<Stage> Stage::parse(const std::string& text, std::string* error) {
  Stage stage;
  stage.text = text;
  const detail::Backend* row = nullptr;
  for (const detail::Backend* b : detail::kBackends) {
    const std::string name = b->name;
    if (text == name || text.rfind(name + ":", 0) == 0) {
      row = b;
      stage.backend = name;
      stage.algorithm = text.size() > name.size() ? text.substr(name.size() + 1) : "";
      break;
    }
  }
  std::string why = row != nullptr && row->knows(stage.algorithm)
                        ? row->classify(stage)
                        : "unknown optimiser '" + text + "'";
  if (why.empty()) return stage;
  if (error != nullptr) {
    why += "; expected ";
    for (const detail::Backend* b : detail::kBackends)
      why += (b == detail::kBackends[0] ? "" : " or ") + b->syntax();
    *error = why;
  }
  return std::nullopt;
}

namespace detail {

const Backend& backend(const Stage& stage) {
  for (const Backend* b : kBackends)
    if (stage.backend == b->name) return *b;
  SLTUNE_DEMAND(false);
  return *kBackends[0];
}

}  // namespace detail
}  // namespace sltune::tune
