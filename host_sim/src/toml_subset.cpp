#include "lwr/sim/toml_subset.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace lwr::sim {

const TomlTable* TomlDocument::find(const std::string& name) const {
  for (const TomlTable& t : tables)
    if (t.name == name) return &t;
  return nullptr;
}

namespace {

struct Cursor {
  const std::string& s;
  std::size_t i = 0;
  int line;
  const std::string& file;
  [[noreturn]] void fail(const std::string& msg) const {
    throw ParseError(file + ":" + std::to_string(line) + ": " + msg);
  }
  void skipSpace() {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
  }
  // Inside arrays, newlines and comments are whitespace.
  void skipSpaceNl() {
    for (;;) {
      skipSpace();
      if (i < s.size() && s[i] == '#') {
        while (i < s.size() && s[i] != '\n') ++i;
      } else if (i < s.size() && (s[i] == '\n' || s[i] == '\r')) {
        if (s[i] == '\n') ++line;
        ++i;
      } else {
        return;
      }
    }
  }
  bool atEnd() const { return i >= s.size(); }
};

bool isKeyChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
}

TomlValue parseValue(Cursor& c, int depth) {
  if (depth > 8) c.fail("arrays nested too deeply");
  c.skipSpace();
  TomlValue v;
  v.line = c.line;
  if (c.atEnd() || c.s[c.i] == '\n' || c.s[c.i] == '#') c.fail("missing value");
  const char ch = c.s[c.i];
  if (ch == '[') {
    v.type = TomlValue::Type::kArray;
    ++c.i;
    c.skipSpaceNl();
    if (!c.atEnd() && c.s[c.i] == ']') {
      ++c.i;
      return v;
    }
    for (;;) {
      v.array.push_back(parseValue(c, depth + 1));
      c.skipSpaceNl();
      if (c.atEnd()) {  // report where the array was opened
        throw ParseError(c.file + ":" + std::to_string(v.line) + ": unterminated array");
      }
      if (c.s[c.i] == ',') {
        ++c.i;
        c.skipSpaceNl();
        if (!c.atEnd() && c.s[c.i] == ']') {  // trailing comma
          ++c.i;
          return v;
        }
        continue;
      }
      if (c.s[c.i] == ']') {
        ++c.i;
        return v;
      }
      c.fail(std::string("expected ',' or ']' in array, found '") + c.s[c.i] + "'");
    }
  }
  if (ch == '"') {
    v.type = TomlValue::Type::kString;
    ++c.i;
    for (;;) {
      if (c.atEnd() || c.s[c.i] == '\n') c.fail("unterminated string");
      char d = c.s[c.i++];
      if (d == '"') break;
      if (d == '\\') {
        if (c.atEnd()) c.fail("unterminated string");
        const char e = c.s[c.i++];
        if (e == '"' || e == '\\') {
          d = e;
        } else if (e == 'n') {
          d = '\n';
        } else {
          c.fail(std::string("unsupported escape '\\") + e + "'");
        }
      }
      v.str.push_back(d);
    }
    return v;
  }
  // Bare token: number or boolean.
  const std::size_t start = c.i;
  while (!c.atEnd() && (std::isalnum(static_cast<unsigned char>(c.s[c.i])) || c.s[c.i] == '.' ||
                        c.s[c.i] == '+' || c.s[c.i] == '-' || c.s[c.i] == '_')) {
    ++c.i;
  }
  const std::string tok = c.s.substr(start, c.i - start);
  if (tok.empty()) c.fail(std::string("unexpected character '") + ch + "'");
  if (tok == "true" || tok == "false") {
    v.type = TomlValue::Type::kBool;
    v.boolean = tok == "true";
    return v;
  }
  if (tok.find('_') != std::string::npos) c.fail("'_' in numbers is not supported: " + tok);
  errno = 0;
  char* end = nullptr;
  const double x = std::strtod(tok.c_str(), &end);
  if (end != tok.c_str() + tok.size() || errno == ERANGE || !std::isfinite(x) ||
      tok.find_first_of("xXpP") != std::string::npos) {
    c.fail("not a number: '" + tok + "'");
  }
  v.type = TomlValue::Type::kNumber;
  v.number = x;
  return v;
}

void expectLineEnd(Cursor& c) {
  c.skipSpace();
  if (c.atEnd()) return;
  if (c.s[c.i] == '#') {
    while (!c.atEnd() && c.s[c.i] != '\n') ++c.i;
  }
  if (!c.atEnd() && c.s[c.i] == '\r') ++c.i;
  if (c.atEnd()) return;
  if (c.s[c.i] != '\n') c.fail(std::string("unexpected text after value: '") + c.s[c.i] + "'");
}

}  // namespace

TomlDocument parseToml(const std::string& text, const std::string& file) {
  TomlDocument doc;
  doc.file = file;
  doc.tables.push_back(TomlTable{"", 1, {}, {}});
  std::set<std::string> seen_tables;
  Cursor c{text, 0, 1, doc.file};
  while (!c.atEnd()) {
    c.skipSpace();
    if (c.atEnd()) break;
    const char ch = c.s[c.i];
    if (ch == '\n') {
      ++c.i;
      ++c.line;
      continue;
    }
    if (ch == '\r' || ch == '#') {
      expectLineEnd(c);
      continue;
    }
    if (ch == '[') {
      ++c.i;
      if (!c.atEnd() && c.s[c.i] == '[') c.fail("arrays of tables ([[...]]) are not supported");
      c.skipSpace();
      const std::size_t start = c.i;
      while (!c.atEnd() && (isKeyChar(c.s[c.i]) || c.s[c.i] == '.')) ++c.i;
      std::string name = c.s.substr(start, c.i - start);
      c.skipSpace();
      if (name.empty() || c.atEnd() || c.s[c.i] != ']' || name.front() == '.' ||
          name.back() == '.' || name.find("..") != std::string::npos) {
        c.fail("malformed table header");
      }
      ++c.i;
      if (!seen_tables.insert(name).second) c.fail("duplicate table [" + name + "]");
      doc.tables.push_back(TomlTable{name, c.line, {}, {}});
      expectLineEnd(c);
      continue;
    }
    if (!isKeyChar(ch)) c.fail(std::string("expected a key, found '") + ch + "'");
    const std::size_t start = c.i;
    while (!c.atEnd() && isKeyChar(c.s[c.i])) ++c.i;
    const std::string key = c.s.substr(start, c.i - start);
    c.skipSpace();
    if (c.atEnd() || c.s[c.i] != '=') c.fail("expected '=' after key '" + key + "'");
    ++c.i;
    const int key_line = c.line;
    TomlValue v = parseValue(c, 0);
    v.line = key_line;
    TomlTable& t = doc.tables.back();
    if (t.values.count(key) != 0) {
      throw ParseError(doc.where(key_line) + "duplicate key '" + key + "'");
    }
    t.values.emplace(key, std::move(v));
    expectLineEnd(c);
  }
  return doc;
}

TomlDocument parseTomlFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path + ":0: cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseToml(ss.str(), path);
}

const TomlValue* TomlReader::get(const std::string& key) const {
  auto it = t_.values.find(key);
  if (it == t_.values.end()) return nullptr;
  t_.used[key] = true;
  return &it->second;
}

bool TomlReader::has(const std::string& key) const { return t_.values.count(key) != 0; }

void TomlReader::fail(const std::string& key, const std::string& msg) const {
  auto it = t_.values.find(key);
  const int line = it == t_.values.end() ? t_.line : it->second.line;
  const std::string where = t_.name.empty() ? "" : " (in [" + t_.name + "])";
  throw ParseError(doc_.where(line) + "'" + key + "'" + where + ": " + msg);
}

const TomlValue& TomlReader::raw(const std::string& key) const {
  const TomlValue* v = get(key);
  if (v == nullptr) fail(key, "required key missing");
  return *v;
}

double TomlReader::number(const std::string& key) const {
  const TomlValue& v = raw(key);
  if (v.type != TomlValue::Type::kNumber) fail(key, "expected a number");
  return v.number;
}

double TomlReader::number(const std::string& key, double def) const {
  return has(key) ? number(key) : def;
}

int TomlReader::integer(const std::string& key, int def) const {
  if (!has(key)) return def;
  const double x = number(key);
  if (x != std::floor(x) || std::fabs(x) > 1e9) fail(key, "expected an integer");
  return static_cast<int>(x);
}

bool TomlReader::boolean(const std::string& key, bool def) const {
  if (!has(key)) return def;
  const TomlValue& v = raw(key);
  if (v.type != TomlValue::Type::kBool) fail(key, "expected true or false");
  return v.boolean;
}

std::string TomlReader::string(const std::string& key, const std::string& def) const {
  if (!has(key)) return def;
  const TomlValue& v = raw(key);
  if (v.type != TomlValue::Type::kString) fail(key, "expected a \"string\"");
  return v.str;
}

std::vector<double> TomlReader::numbers(const std::string& key, int expected_size) const {
  const TomlValue& v = raw(key);
  if (v.type != TomlValue::Type::kArray) fail(key, "expected an array of numbers");
  std::vector<double> out;
  for (const TomlValue& e : v.array) {
    if (e.type != TomlValue::Type::kNumber) fail(key, "expected an array of numbers");
    out.push_back(e.number);
  }
  if (expected_size >= 0 && static_cast<int>(out.size()) != expected_size) {
    fail(key, "expected " + std::to_string(expected_size) + " numbers, got " +
                  std::to_string(out.size()));
  }
  return out;
}

std::vector<std::vector<double>> TomlReader::numberRows(const std::string& key,
                                                        int row_size) const {
  const TomlValue& v = raw(key);
  if (v.type != TomlValue::Type::kArray) fail(key, "expected an array of arrays");
  std::vector<std::vector<double>> out;
  for (const TomlValue& row : v.array) {
    if (row.type != TomlValue::Type::kArray) fail(key, "expected an array of arrays");
    std::vector<double> r;
    for (const TomlValue& e : row.array) {
      if (e.type != TomlValue::Type::kNumber) fail(key, "expected numbers in the rows");
      r.push_back(e.number);
    }
    if (static_cast<int>(r.size()) != row_size) {
      fail(key, "each row needs " + std::to_string(row_size) + " numbers, got " +
                    std::to_string(r.size()));
    }
    out.push_back(r);
  }
  return out;
}

void rejectUnusedKeys(const TomlDocument& doc) {
  int best_line = 0;
  std::string msg;
  for (const TomlTable& t : doc.tables) {
    for (const auto& [key, v] : t.values) {
      if (t.used.count(key) == 0 && (msg.empty() || v.line < best_line)) {
        best_line = v.line;
        msg = "unknown key '" + key + "'" + (t.name.empty() ? "" : " in [" + t.name + "]");
      }
    }
  }
  if (!msg.empty()) throw ParseError(doc.where(best_line) + msg);
}

}  // namespace lwr::sim
