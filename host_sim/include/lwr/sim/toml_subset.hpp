// A small strict reader for the TOML subset used by scenario files (docs/scenarios.md):
//   # comments, blank lines, [table] / [table.sub] headers, key = value with value one of
//   number (integer or float, sign, exponent), true/false, "string" (\" and \\ escapes),
//   array of values [a, b, ...] (nestable, may span lines until the brackets close).
// Anything else is an error "file:line: message" (ParseError); duplicate keys and tables are
// errors. Consumers mark the keys they read; unread keys are reported as unknown.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace lwr::sim {

class ParseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TomlValue {
  enum class Type { kNumber, kBool, kString, kArray };
  Type type = Type::kNumber;
  double number = 0.0;
  bool boolean = false;
  std::string str;
  std::vector<TomlValue> array;
  int line = 0;
};

struct TomlTable {
  std::string name;  // "" = the top level
  int line = 0;
  std::map<std::string, TomlValue> values;
  mutable std::map<std::string, bool> used;
};

struct TomlDocument {
  std::string file;
  std::vector<TomlTable> tables;  // tables[0] is the top level
  const TomlTable* find(const std::string& name) const;
  std::string where(int line) const { return file + ":" + std::to_string(line) + ": "; }
};

TomlDocument parseToml(const std::string& text, const std::string& file);
TomlDocument parseTomlFile(const std::string& path);  // ParseError if unreadable

// Typed, strict access to a table. Every getter marks the key as used and throws
// ParseError "file:line: message" on a wrong type or size.
class TomlReader {
 public:
  TomlReader(const TomlDocument& doc, const TomlTable& table) : doc_(doc), t_(table) {}
  bool has(const std::string& key) const;
  double number(const std::string& key) const;
  double number(const std::string& key, double def) const;
  int integer(const std::string& key, int def) const;
  bool boolean(const std::string& key, bool def) const;
  std::string string(const std::string& key, const std::string& def) const;
  std::vector<double> numbers(const std::string& key, int expected_size = -1) const;
  std::vector<std::vector<double>> numberRows(const std::string& key, int row_size) const;
  const TomlValue& raw(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& msg) const;
  const TomlTable& table() const { return t_; }

 private:
  const TomlValue* get(const std::string& key) const;
  const TomlDocument& doc_;
  const TomlTable& t_;
};

// Throws ParseError for the first key never read through a TomlReader, in file order.
void rejectUnusedKeys(const TomlDocument& doc);

}  // namespace lwr::sim
