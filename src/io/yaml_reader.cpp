#include "sltune/io/yaml_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "sltune/error.hpp"
#include "text.hpp"

namespace sltune::io {
namespace {

using detail::join;

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string suggestion(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_d = std::max<size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const size_t d = edit_distance(word, c);
    if (d < best_d) best_d = d, best = c;
  }
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

YamlNode::YamlNode(const YAML::Node& node, std::shared_ptr<const std::string> file,
                   std::string path, const YAML::Node* key)
    : node_(std::make_unique<YAML::Node>(node)), file_(std::move(file)), path_(std::move(path)) {
  const YAML::Mark m = key != nullptr && (node.IsNull() || node.Mark().line < 0) ? key->Mark()
                                                                                  : node.Mark();
  line_ = m.line;
  col_ = m.column;
}
YamlNode::YamlNode(const YamlNode& o)
    : node_(std::make_unique<YAML::Node>(*o.node_)), file_(o.file_), path_(o.path_),
      line_(o.line_), col_(o.col_) {}
YamlNode& YamlNode::operator=(const YamlNode& o) {
  node_ = std::make_unique<YAML::Node>(*o.node_);
  file_ = o.file_;
  path_ = o.path_;
  line_ = o.line_;
  col_ = o.col_;
  return *this;
}
YamlNode::~YamlNode() = default;

void YamlNode::fail(const std::string& message) const {
  const std::string where = path_.empty() ? "" : path_ + ": ";
  if (line_ < 0) throw ConfigError(*file_, where + message);
  throw ConfigError(*file_, line_ + 1, col_ + 1, where + message);
}

std::string YamlNode::position() const {
  if (line_ < 0) return *file_;
  return *file_ + ":" + std::to_string(line_ + 1) + ":" + std::to_string(col_ + 1);
}

bool YamlNode::is_map() const { return node_->IsMap(); }
bool YamlNode::is_sequence() const { return node_->IsSequence(); }

std::string YamlNode::describe_kind() const {
  if (node_->IsMap()) return "a mapping";
  if (node_->IsSequence()) return "a list";
  if (node_->IsNull()) return "nothing";
  return "'" + node_->Scalar() + "'";
}

const YamlNode& YamlNode::expect_map(std::initializer_list<const char*> allowed) const {
  return expect_map(std::vector<std::string>(allowed.begin(), allowed.end()));
}

const YamlNode& YamlNode::expect_map(const std::vector<std::string>& allowed) const {
  check_keys(&allowed, "a mapping with keys " + join(allowed));
  return *this;
}

const YamlNode& YamlNode::expect_unique_keys() const {
  check_keys(nullptr, "a mapping");
  return *this;
}

void YamlNode::check_keys(const std::vector<std::string>* allowed,
                          const std::string& expected) const {
  if (!node_->IsMap()) fail("expected " + expected + ", got " + describe_kind());
  std::set<std::string> seen;
  for (const auto& kv : *node_) {
    const YamlNode key(kv.first, file_, path_);
    if (!kv.first.IsScalar()) key.fail("expected a plain key, got " + key.describe_kind());
    const std::string k = kv.first.Scalar();
    if (!seen.insert(k).second) key.fail("duplicate key '" + k + "'; each key may appear once");
    if (allowed != nullptr && std::find(allowed->begin(), allowed->end(), k) == allowed->end())
      key.fail("unknown key '" + k + "'" + suggestion(k, *allowed) + "; expected one of " +
               join(*allowed));
  }
}

bool YamlNode::has(const std::string& key) const { return node_->IsMap() && find(key); }

YamlNode YamlNode::at(const std::string& key, const char* expected) const {
  auto v = find(key);
  if (!v) fail("missing key '" + key + "' (" + expected + ")");
  return *v;
}

std::optional<YamlNode> YamlNode::find(const std::string& key) const {
  if (!node_->IsMap()) fail("expected a mapping, got " + describe_kind());
  for (const auto& kv : *node_)
    if (kv.first.IsScalar() && kv.first.Scalar() == key)
      return YamlNode(kv.second, file_, path_.empty() ? key : path_ + "." + key, &kv.first);
  return std::nullopt;
}

std::vector<std::pair<std::string, YamlNode>> YamlNode::entries() const {
  expect_unique_keys();
  std::vector<std::pair<std::string, YamlNode>> out;
  for (const auto& kv : *node_) {
    const std::string k = kv.first.Scalar();
    out.emplace_back(k, YamlNode(kv.second, file_, path_.empty() ? k : path_ + "." + k, &kv.first));
  }
  return out;
}

std::vector<YamlNode> YamlNode::items(const char* expected) const {
  if (!node_->IsSequence()) fail(std::string("expected a list of ") + expected + ", got " + describe_kind());
  std::vector<YamlNode> out;
  int i = 0;
  for (const auto& v : *node_) out.emplace_back(v, file_, path_ + "[" + std::to_string(i++) + "]");
  return out;
}

double YamlNode::number() const {
  if (!node_->IsScalar() || node_->Tag() == "!") fail("expected a number, got " + describe_kind());
  std::string s = node_->Scalar();
  if (!s.empty() && s[0] == '+') s.erase(0, 1);
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) {
    std::string lower = s;
    std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
    if (lower.find("nan") != std::string::npos || lower.find("inf") != std::string::npos)
      fail("expected a finite number, got '" + node_->Scalar() + "'");
    fail("expected a number, got " + describe_kind());
  }
  return v;
}

double YamlNode::number(const std::string& key, double fallback) const {
  auto v = find(key);
  return v ? v->number() : fallback;
}

double YamlNode::positive() const {
  const double v = number();
  if (!(v > 0)) fail("expected a positive number, got " + node_->Scalar());
  return v;
}

double YamlNode::non_negative() const {
  const double v = number();
  if (!(v >= 0)) fail("expected a number >= 0, got " + node_->Scalar());
  return v;
}

long YamlNode::integer() const {
  if (!node_->IsScalar() || node_->Tag() == "!") fail("expected a whole number, got " + describe_kind());
  const std::string& s = node_->Scalar();
  long v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size())
    fail("expected a whole number, got " + describe_kind());
  return v;
}

std::string YamlNode::string() const {
  if (!node_->IsScalar()) fail("expected a text value, got " + describe_kind());
  return node_->Scalar();
}

std::string YamlNode::choice(const std::vector<std::string>& choices) const {
  const std::string v = string();
  if (std::find(choices.begin(), choices.end(), v) == choices.end())
    fail("unknown value '" + v + "'" + suggestion(v, choices) + "; expected one of " +
         join(choices));
  return v;
}

YamlNode load_yaml_text(const std::string& text, const std::string& name) {
  auto file = std::make_shared<const std::string>(name);
  try {
    return YamlNode(YAML::Load(text), file, "");
  } catch (const YAML::Exception& e) {
    if (e.mark.is_null()) throw ConfigError(name, "YAML syntax error: " + e.msg);
    throw ConfigError(name, e.mark.line + 1, e.mark.column + 1, "YAML syntax error: " + e.msg);
  }
}

YamlNode load_yaml_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return load_yaml_text(ss.str(), path);
}

}  // namespace sltune::io
