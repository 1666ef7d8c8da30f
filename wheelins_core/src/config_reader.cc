// ConfigReader (wheelins/core/config.h): YAML loading, typed access with
// ranges, unit-free values, path resolution and the unknown-key check. The
// run configuration built on it is in run_config.cc; the keys, units,
// defaults and ranges are documented in docs/config.md.
#include "wheelins/core/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "config_text.h"
#include "wheelins/core/error.h"

namespace wheelins {

using config_internal::FormatRange;
using config_internal::Trim;

namespace {

std::string Describe(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  if (n.IsNull()) return "nothing (null)";
  return "an undefined value";
}

bool ParseDouble(const std::string& text, double* out) {
  const std::string t = Trim(text);
  if (t.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE) return false;
  *out = v;
  return true;
}

// Throws InputError on the first key that appears twice in one mapping
// (anywhere in the document): yaml-cpp would keep one of them silently; and
// on a key that is not a plain scalar (a list or a mapping used as a key, or
// YAML's explicit `? ` key), which no reader could name (found by
// fuzz_config: yaml-cpp's bad-conversion exception escaped the key walk).
void CheckKeys(const std::string& file, const YAML::Node& root) {
  std::vector<std::pair<YAML::Node, std::string>> pending{{root, ""}};  // (node, key path)
  while (!pending.empty()) {
    const YAML::Node node = pending.back().first;
    const std::string prefix = pending.back().second;
    pending.pop_back();
    if (node.IsSequence()) {
      for (std::size_t i = 0; i < node.size(); ++i) {
        pending.emplace_back(node[i], prefix + "[" + std::to_string(i) + "]");
      }
      continue;
    }
    if (!node.IsMap()) continue;
    std::map<std::string, int> first_line;  // key -> line (1-based)
    for (const auto& kv : node) {
      const int line = kv.first.Mark().line + 1;
      if (!kv.first.IsScalar()) {
        throw InputError(file,
                         "line " + std::to_string(line) + ", key " +
                             (prefix.empty() ? "at the top level" : "in " + prefix),
                         "a key must be a plain name (this one is a YAML list, mapping or "
                         "`? ` complex key)");
      }
      const std::string key = kv.first.Scalar();
      const std::string full = prefix.empty() ? key : prefix + "." + key;
      const auto [it, inserted] = first_line.emplace(key, line);
      if (!inserted) {
        throw InputError(file, "line " + std::to_string(line) + ", key " + full,
                         "duplicate key (first at line " + std::to_string(it->second) +
                             "): give each key once");
      }
      pending.emplace_back(kv.second, full);
    }
  }
}

}  // namespace

struct ConfigReader::Shared {
  std::string file;
  std::string base_dir;
  std::set<std::string> used;      // full key paths asked for or ignored
  std::set<std::string> children;  // full key paths obtained through Child
};

ConfigReader::ConfigReader(std::shared_ptr<Shared> shared, std::shared_ptr<YAML::Node> node,
                           std::string prefix)
    : shared_(std::move(shared)), node_(std::move(node)), prefix_(std::move(prefix)) {}

ConfigReader ConfigReader::Load(const std::string& path) {
  namespace fs = std::filesystem;
  auto shared = std::make_shared<Shared>();
  shared->file = path;
  std::error_code ec;
  if (!fs::exists(path, ec) || fs::is_directory(path, ec)) {
    throw InputError(path, "", "configuration file not found (or is a folder)");
  }
  shared->base_dir = fs::absolute(fs::path(path), ec).parent_path().string();
  auto node = std::make_shared<YAML::Node>();
  try {
    *node = YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    throw InputError(path, "line " + std::to_string(e.mark.line + 1),
                     "YAML syntax error: " + e.msg);
  } catch (const YAML::BadFile&) {
    throw InputError(path, "", "cannot open the configuration file");
  } catch (const YAML::Exception& e) {
    throw InputError(path, "", std::string("YAML error: ") + e.what());
  }
  CheckKeys(path, *node);
  if (node->IsNull()) {
    *node = YAML::Node(YAML::NodeType::Map);  // an empty file is an empty mapping
  } else if (!node->IsMap()) {
    throw InputError(path, "line " + std::to_string(node->Mark().line + 1),
                     "the configuration must be a YAML mapping (key: value), got " +
                         Describe(*node));
  }
  return ConfigReader(shared, node, "");
}

const std::string& ConfigReader::file() const { return shared_->file; }
const std::string& ConfigReader::base_dir() const { return shared_->base_dir; }

std::string ConfigReader::KeyPath(const std::string& key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

InputError ConfigReader::Error(const std::string& key, const std::string& what) const {
  std::string where;
  if (node_ && node_->IsMap()) {
    const YAML::Node& map = *node_;
    const YAML::Node value = map[key];
    if (value.IsDefined() && value.Mark().line >= 0) {
      where = "line " + std::to_string(value.Mark().line + 1) + ", ";
    }
  }
  return InputError(shared_->file, where + "key " + KeyPath(key), what);
}

bool ConfigReader::Has(const std::string& key) const {
  if (!node_ || !node_->IsMap()) return false;
  const YAML::Node& map = *node_;
  return map[key].IsDefined();
}

std::vector<std::string> ConfigReader::Keys() const {
  std::vector<std::string> keys;
  if (!node_ || !node_->IsMap()) return keys;
  for (const auto& kv : *node_) keys.push_back(kv.first.as<std::string>());
  return keys;
}

ConfigReader ConfigReader::Child(const std::string& key, bool required) const {
  const std::string full = KeyPath(key);
  shared_->used.insert(full);
  shared_->children.insert(full);
  if (!Has(key)) {
    if (required) throw Error(key, "missing required section");
    return ConfigReader(shared_, nullptr, full);
  }
  const YAML::Node& map = *node_;
  const YAML::Node value = map[key];
  if (value.IsNull()) return ConfigReader(shared_, nullptr, full);  // "key:" with nothing
  if (!value.IsMap()) throw Error(key, "expected a mapping (a section), got " + Describe(value));
  return ConfigReader(shared_, std::make_shared<YAML::Node>(value), full);
}

void ConfigReader::Ignore(const std::string& key) const { shared_->used.insert(KeyPath(key)); }

namespace {
// Fetches a defined value or throws "missing required key".
YAML::Node Fetch(const ConfigReader& r, const YAML::Node* node, const std::string& key) {
  if (!node || !node->IsMap() || !(*node)[key].IsDefined()) {
    throw r.Error(key, "missing required key");
  }
  return (*node)[key];
}
}  // namespace

double ConfigReader::Number(const std::string& key, double lo, double hi) const {
  shared_->used.insert(KeyPath(key));
  const YAML::Node value = Fetch(*this, node_.get(), key);
  double v = 0.0;
  if (!value.IsScalar() || !ParseDouble(value.Scalar(), &v)) {
    throw Error(key, "expected a number in " + FormatRange(lo, hi) + ", got " + Describe(value));
  }
  if (!std::isfinite(v) || v < lo || v > hi) {
    throw Error(key, "value " + value.Scalar() + " is out of range " + FormatRange(lo, hi));
  }
  return v;
}

double ConfigReader::Number(const std::string& key, double def, double lo, double hi) const {
  shared_->used.insert(KeyPath(key));
  return Has(key) ? Number(key, lo, hi) : def;
}

int ConfigReader::Integer(const std::string& key, int def, int lo, int hi) const {
  shared_->used.insert(KeyPath(key));
  if (!Has(key)) return def;
  const YAML::Node& map = *node_;
  const YAML::Node value = map[key];
  const std::string text = value.IsScalar() ? Trim(value.Scalar()) : std::string();
  errno = 0;
  char* end = nullptr;
  const long v = text.empty() ? 0 : std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
    throw Error(key, "expected an integer in " + FormatRange(lo, hi) + ", got " + Describe(value));
  }
  if (v < lo || v > hi) {
    throw Error(key, "value " + text + " is out of range " + FormatRange(lo, hi));
  }
  return static_cast<int>(v);
}

bool ConfigReader::Bool(const std::string& key, bool def) const {
  shared_->used.insert(KeyPath(key));
  if (!Has(key)) return def;
  const YAML::Node& map = *node_;
  const YAML::Node value = map[key];
  if (value.IsScalar()) {
    std::string t = Trim(value.Scalar());
    std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return std::tolower(c); });
    // YAML 1.1 booleans, and 0/1 as the original Wheel-INS configs write them.
    if (t == "true" || t == "yes" || t == "on" || t == "1") return true;
    if (t == "false" || t == "no" || t == "off" || t == "0") return false;
  }
  throw Error(key, "expected true or false, got " + Describe(value));
}

std::string ConfigReader::String(const std::string& key) const {
  shared_->used.insert(KeyPath(key));
  const YAML::Node value = Fetch(*this, node_.get(), key);
  if (!value.IsScalar()) throw Error(key, "expected a string, got " + Describe(value));
  return value.Scalar();
}

std::string ConfigReader::String(const std::string& key, const std::string& def) const {
  shared_->used.insert(KeyPath(key));
  return Has(key) ? String(key) : def;
}

std::string ConfigReader::Choice(const std::string& key, const std::string& def,
                                 const std::vector<std::string>& choices) const {
  const std::string v = String(key, def);
  if (std::find(choices.begin(), choices.end(), v) == choices.end()) {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    throw Error(key, "expected one of {" + list + "}, got '" + v + "'");
  }
  return v;
}

std::vector<double> ConfigReader::Numbers(const std::string& key, int n) const {
  shared_->used.insert(KeyPath(key));
  const YAML::Node value = Fetch(*this, node_.get(), key);
  const std::string expected =
      n < 0 ? std::string("a list of numbers") : "a list of " + std::to_string(n) + " numbers";
  if (!value.IsSequence()) throw Error(key, "expected " + expected + ", got " + Describe(value));
  if (n >= 0 && value.size() != static_cast<std::size_t>(n)) {
    throw Error(key, "expected " + expected + ", got " + std::to_string(value.size()));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < value.size(); ++i) {
    double v = 0.0;
    if (!value[i].IsScalar() || !ParseDouble(value[i].Scalar(), &v) || !std::isfinite(v)) {
      throw Error(key, "element " + std::to_string(i) + ": expected a finite number, got " +
                           Describe(value[i]));
    }
    out.push_back(v);
  }
  return out;
}

Vec3 ConfigReader::Vector3(const std::string& key) const {
  const std::vector<double> v = Numbers(key, 3);
  return Vec3(v[0], v[1], v[2]);
}

Vec3 ConfigReader::Vector3(const std::string& key, const Vec3& def) const {
  shared_->used.insert(KeyPath(key));
  return Has(key) ? Vector3(key) : def;
}

Vec3 ConfigReader::Vector3(const std::string& key, const Vec3& def, double lo, double hi) const {
  const Vec3 v = Vector3(key, def);
  for (int i = 0; i < 3; ++i) {
    if (v[i] < lo || v[i] > hi) {
      throw Error(key, "element " + std::to_string(i) + " (" + std::to_string(v[i]) +
                           ") is out of range " + FormatRange(lo, hi));
    }
  }
  return v;
}

Mat3 ConfigReader::Matrix3(const std::string& key) const {
  constexpr int kDim = 3;
  shared_->used.insert(KeyPath(key));
  const YAML::Node value = Fetch(*this, node_.get(), key);
  std::vector<double> flat;
  if (value.IsSequence() && value.size() == kDim && value[0].IsSequence()) {
    for (int r = 0; r < kDim; ++r) {
      if (!value[r].IsSequence() || value[r].size() != kDim) {
        throw Error(key, "row " + std::to_string(r) + ": expected 3 numbers");
      }
      for (int c = 0; c < kDim; ++c) {
        double v = 0.0;
        if (!value[r][c].IsScalar() || !ParseDouble(value[r][c].Scalar(), &v) ||
            !std::isfinite(v)) {
          throw Error(key, "row " + std::to_string(r) + ": expected a finite number, got " +
                               Describe(value[r][c]));
        }
        flat.push_back(v);
      }
    }
  } else if (value.IsSequence() && value.size() == kDim * kDim) {
    flat = Numbers(key, kDim * kDim);
  } else {
    throw Error(key, "expected a 3x3 matrix (3 rows of 3 numbers, or 9 numbers), got " +
                         Describe(value));
  }
  Mat3 m;
  for (int r = 0; r < kDim; ++r)
    for (int c = 0; c < kDim; ++c) m(r, c) = flat[r * kDim + c];
  return m;
}

std::vector<std::vector<double>> ConfigReader::NumberRows(const std::string& key,
                                                          int cols) const {
  shared_->used.insert(KeyPath(key));
  const YAML::Node value = Fetch(*this, node_.get(), key);
  const std::string expected = "a list of rows of " + std::to_string(cols) + " numbers";
  if (!value.IsSequence()) throw Error(key, "expected " + expected + ", got " + Describe(value));
  std::vector<std::vector<double>> rows;
  for (std::size_t r = 0; r < value.size(); ++r) {
    const std::string row = "row " + std::to_string(r);
    if (!value[r].IsSequence() || value[r].size() != static_cast<std::size_t>(cols)) {
      throw Error(key, row + ": expected " + std::to_string(cols) + " numbers, got " +
                           Describe(value[r]));
    }
    std::vector<double> numbers;
    for (int c = 0; c < cols; ++c) {
      double v = 0.0;
      if (!value[r][c].IsScalar() || !ParseDouble(value[r][c].Scalar(), &v) || !std::isfinite(v)) {
        throw Error(key, row + ": expected a finite number, got " + Describe(value[r][c]));
      }
      numbers.push_back(v);
    }
    rows.push_back(std::move(numbers));
  }
  return rows;
}

bool ConfigReader::IsMapping(const std::string& key) const {
  if (!Has(key)) return false;
  const YAML::Node& map = *node_;
  return map[key].IsMap();
}

std::vector<ConfigReader> ConfigReader::Items(const std::string& key) const {
  const std::string full = KeyPath(key);
  shared_->used.insert(full);
  std::vector<ConfigReader> items;
  if (!Has(key)) return items;
  const YAML::Node& map = *node_;
  const YAML::Node value = map[key];
  if (!value.IsSequence()) throw Error(key, "expected a list of mappings, got " + Describe(value));
  shared_->children.insert(full);
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string item = full + "[" + std::to_string(i) + "]";
    if (!value[i].IsMap()) {
      throw Error(key, "item " + std::to_string(i) + ": expected a mapping (key: value), got " +
                           Describe(value[i]));
    }
    shared_->used.insert(item);
    shared_->children.insert(item);
    items.push_back(ConfigReader(shared_, std::make_shared<YAML::Node>(value[i]), item));
  }
  return items;
}

int ConfigReader::line() const {
  return node_ && node_->Mark().line >= 0 ? node_->Mark().line + 1 : 0;
}

std::string ConfigReader::Path(const std::string& key) const {
  return ResolvePath(String(key), shared_->base_dir);
}

std::string ConfigReader::Path(const std::string& key, const std::string& def) const {
  shared_->used.insert(KeyPath(key));
  if (!Has(key)) return def.empty() ? def : ResolvePath(def, shared_->base_dir);
  return Path(key);
}

void ConfigReader::CheckNoUnknownKeys() const {
  std::vector<std::pair<int, std::string>> unknown;  // (line, key path)
  // Iterative walk over this mapping and the children obtained through Child.
  std::vector<ConfigReader> pending{*this};
  while (!pending.empty()) {
    const ConfigReader r = pending.back();
    pending.pop_back();
    if (!r.node_ || !r.node_->IsMap()) continue;
    for (const auto& kv : *r.node_) {
      const std::string key = kv.first.as<std::string>();
      const std::string full = r.KeyPath(key);
      if (!shared_->used.count(full)) {
        unknown.emplace_back(kv.first.Mark().line + 1, full);
      } else if (shared_->children.count(full) && kv.second.IsMap()) {
        pending.push_back(ConfigReader(shared_, std::make_shared<YAML::Node>(kv.second), full));
      } else if (shared_->children.count(full) && kv.second.IsSequence()) {
        for (std::size_t i = 0; i < kv.second.size(); ++i) {  // Items(): lists of mappings
          const std::string item = full + "[" + std::to_string(i) + "]";
          if (shared_->children.count(item) && kv.second[i].IsMap())
            pending.push_back(
                ConfigReader(shared_, std::make_shared<YAML::Node>(kv.second[i]), item));
        }
      }
    }
  }
  if (unknown.empty()) return;
  std::sort(unknown.begin(), unknown.end());
  std::string list;
  for (std::size_t i = 1; i < unknown.size(); ++i) {
    list += (list.empty() ? "" : ", ") + unknown[i].second + " (line " +
            std::to_string(unknown[i].first) + ")";
  }
  throw InputError(shared_->file,
                   "line " + std::to_string(unknown[0].first) + ", key " + unknown[0].second,
                   "unknown key (mistyped? every key is listed in docs/config.md)" +
                       (list.empty() ? std::string() : "; also unknown: " + list));
}

std::string ResolvePath(const std::string& path, const std::string& base_dir) {
  namespace fs = std::filesystem;
  if (path.empty()) return path;
  std::string p = path;
  if (p[0] == '~' && (p.size() == 1 || p[1] == '/')) {
    const char* home = std::getenv("HOME");
    p = std::string(home ? home : "") + p.substr(1);
  }
  fs::path fp(p);
  if (fp.is_relative() && !base_dir.empty()) fp = fs::path(base_dir) / fp;
  return fp.lexically_normal().string();
}

}  // namespace wheelins
