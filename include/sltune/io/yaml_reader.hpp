// Strict reading of YAML input files. yaml-cpp alone accepts duplicate keys, loads .nan/.inf and
// reports a missing key without a position; every read here checks those and throws
// ConfigError("FILE:LINE:COL: what is wrong, what was expected").
#pragma once

#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace YAML {
class Node;
}

namespace sltune::io {

/// A node of a YAML file, with its position and a dotted path for messages.
class YamlNode {
 public:
  /// `key` (optional) is the mapping key this value sits under: an empty value has no position
  /// of its own, so messages about it point at its key.
  YamlNode(const YAML::Node& node, std::shared_ptr<const std::string> file, std::string path,
           const YAML::Node* key = nullptr);
  YamlNode(const YamlNode&);
  YamlNode& operator=(const YamlNode&);
  ~YamlNode();

  /// Throws ConfigError at this node's position.
  [[noreturn]] void fail(const std::string& message) const;
  /// "FILE:LINE:COL" of this node (for a warning there).
  std::string position() const;

  const std::string& path() const { return path_; }
  const std::string& file() const { return *file_; }
  bool is_map() const;
  bool is_sequence() const;

  /// Checks that this is a mapping with no duplicate keys and no key outside `allowed`.
  const YamlNode& expect_map(std::initializer_list<const char*> allowed) const;
  /// Same, with the allowed keys given at run time.
  const YamlNode& expect_map(const std::vector<std::string>& allowed) const;
  /// Checks that this is a mapping with no duplicate keys; any key is allowed.
  const YamlNode& expect_unique_keys() const;
  bool has(const std::string& key) const;
  /// The value under `key`; missing is an error at this mapping's position.
  YamlNode at(const std::string& key, const char* expected) const;
  std::optional<YamlNode> find(const std::string& key) const;
  /// Entries of a mapping in file order.
  std::vector<std::pair<std::string, YamlNode>> entries() const;
  /// Items of a sequence (error if not a sequence).
  std::vector<YamlNode> items(const char* expected) const;

  double number() const;              ///< finite number
  double positive() const;            ///< finite and > 0
  double non_negative() const;        ///< finite and >= 0
  long integer() const;
  std::string string() const;         ///< a scalar
  /// One of `choices`; anything else is an error that lists them.
  std::string choice(const std::vector<std::string>& choices) const;

  double number(const std::string& key) const { return at(key, "a number").number(); }
  double number(const std::string& key, double fallback) const;

 private:
  std::unique_ptr<YAML::Node> node_;
  std::shared_ptr<const std::string> file_;
  std::string path_;
  int line_ = -1, col_ = -1;  ///< 0-based position for messages

  std::string describe_kind() const;
  void check_keys(const std::vector<std::string>* allowed, const std::string& expected) const;
};

/// Parses `path` (syntax errors become ConfigError with their position).
YamlNode load_yaml_file(const std::string& path);
/// Parses `text` as if it were the file `name` (for tests and embedded problems).
YamlNode load_yaml_text(const std::string& text, const std::string& name);

/// "did you mean 'x'?" suffix for a misspelled word, or "".
std::string suggestion(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace sltune::io
