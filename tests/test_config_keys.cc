// Every configuration key named in a message of the toolkit exists (issue
// 12: an error told the user to configure `initial.attitude`, a key that
// does not exist; it is `initial.attitude_rpy`).
//
// The known keys are the ones docs/config.md documents (every key the
// ConfigReader reads is documented there, the project's rule): in "Native
// layout", each "### `section`" table row "| `key` |" is section.key (a row
// that already starts with a section name is taken as it is); in "Original
// Wheel-INS layout" the first cell is the original key. Prefixes of known
// keys (sub-sections such as ekf.stationary) are known too.
// The sources (every .h/.cc of the libraries and apps) are scanned for
// string literals holding a dotted name whose first part is a config section
// (imu.path, ekf.stationary.window, ...); a file name (imu.bin, truth.txt)
// or a source file (mechanization.h) is not a key. Each must be known.
// The module sections read by one function each (`smoother`, `calibration`)
// are also checked both ways: every key their reader asks for
// (s.Number("window", ...)) is documented, and every documented key is read.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

const std::string kSource = WHEELINS_SOURCE_DIR;

const std::set<std::string> kSections = {
    "imu",     "truth", "odometer", "output",   "installation", "body",       "imu_noise",
    "initial", "mechanization", "updates", "ekf", "imunoise", "smoother", "calibration"};
const std::set<std::string> kFileExtensions = {"bin", "txt", "yaml", "csv", "json",
                                               "nav", "md",  "h",    "cc",  "py"};

std::vector<std::string> Backticked(const std::string& text) {
  std::vector<std::string> out;
  static const std::regex re("`([^`]+)`");
  for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it)
    out.push_back((*it)[1]);
  return out;
}

std::set<std::string> DocumentedKeys(const std::string& config_md) {
  std::ifstream in(config_md);
  std::set<std::string> keys;
  std::string line;
  enum { kOther, kNative, kOriginal } part = kOther;
  std::vector<std::string> sections;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) {
      part = line.find("Native layout") != std::string::npos     ? kNative
             : line.find("Original Wheel-INS") != std::string::npos ? kOriginal
                                                                    : kOther;
      sections.clear();
      continue;
    }
    if (line.rfind("### ", 0) == 0) {
      const std::string head = line.substr(0, line.find(" — "));
      sections = Backticked(head);
      continue;
    }
    if (line.rfind("| `", 0) != 0) continue;
    const std::string cell = line.substr(1, line.find('|', 1) - 1);
    for (const std::string& key : Backticked(cell)) {
      if (part == kOriginal) {
        keys.insert(key);
      } else if (part == kNative) {
        const std::string first = key.substr(0, key.find('.'));
        bool qualified = false;
        for (const std::string& s : sections) qualified = qualified || s == first;
        if (qualified) {
          keys.insert(key);
        } else {
          for (const std::string& s : sections) keys.insert(s + "." + key);
        }
      }
    }
  }
  std::set<std::string> with_prefixes = keys;
  for (const std::string& k : keys)
    for (std::size_t p = k.find('.'); p != std::string::npos; p = k.find('.', p + 1))
      with_prefixes.insert(k.substr(0, p));
  return with_prefixes;
}

// Dotted names in the string literals of `text` whose first part is a
// section, with their line numbers ("<line>: <name>").
std::vector<std::pair<int, std::string>> KeyMentions(const std::string& text) {
  std::vector<std::pair<int, std::string>> out;
  static const std::regex literal("\"((?:[^\"\\\\]|\\\\.)*)\"");
  static const std::regex dotted("(^|[^A-Za-z0-9_.])([a-z_]+(\\.[A-Za-z_][A-Za-z0-9_]*)+)");
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    for (std::sregex_iterator it(line.begin(), line.end(), literal), end; it != end; ++it) {
      const std::string s = (*it)[1];
      for (std::sregex_iterator d(s.begin(), s.end(), dotted), e; d != e; ++d) {
        const std::string name = (*d)[2];
        const std::string first = name.substr(0, name.find('.'));
        const std::string last = name.substr(name.rfind('.') + 1);
        if (kSections.count(first) && !kFileExtensions.count(last)) out.emplace_back(n, name);
      }
    }
  }
  return out;
}

// The text of every .h/.cc under the module folders, by path.
std::vector<std::pair<std::string, std::string>> Sources() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const char* dir : {"wheelins_core", "estimation", "ekf", "evaluation", "importers",
                          "simulator", "smoother", "factors", "apps"}) {
    const std::filesystem::path root = std::filesystem::path(kSource) / dir;
    if (!std::filesystem::is_directory(root)) continue;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".cc" && ext != ".h") continue;
      std::ifstream in(entry.path());
      std::stringstream text;
      text << in.rdbuf();
      out.emplace_back(entry.path().string(), text.str());
    }
  }
  return out;
}

// The keys that the definition of `function(const ConfigReader& r)` in
// `sources` reads through r (r.Number("key", ...), r.Bool, ...); fails the
// test if there is not exactly one definition.
std::set<std::string> KeysReadBy(const std::vector<std::pair<std::string, std::string>>& sources,
                                 const std::string& function) {
  const std::regex head("\\b" + function + "\\(const ConfigReader& ([A-Za-z_]+)\\) \\{");
  std::set<std::string> keys;
  int definitions = 0;
  for (const auto& [path, text] : sources) {
    std::smatch m;
    if (!std::regex_search(text, m, head)) continue;
    ++definitions;
    const std::size_t begin = static_cast<std::size_t>(m.position(0) + m.length(0));
    const std::size_t end = text.find("\n}\n", begin);
    const std::string body = text.substr(begin, end - begin);
    const std::regex call("\\b" + m[1].str() +
                          "\\.(Number|Integer|Bool|Choice|String|Path|Vector3|Numbers|Matrix3|"
                          "Child|Ignore)\\(\"([A-Za-z0-9_]+)\"");
    for (std::sregex_iterator it(body.begin(), body.end(), call), e; it != e; ++it)
      keys.insert((*it)[2]);
  }
  EXPECT_EQ(definitions, 1) << function << " defined " << definitions << " times";
  return keys;
}

// The documented keys section.key of `section` (without the section).
std::set<std::string> DocumentedKeysOf(const std::set<std::string>& keys,
                                       const std::string& section) {
  std::set<std::string> out;
  for (const std::string& k : keys) {
    if (k.rfind(section + ".", 0) == 0) out.insert(k.substr(section.size() + 1));
  }
  return out;
}

TEST(ConfigKeys, DocumentedKeysAreParsed) {
  const std::set<std::string> keys = DocumentedKeys(kSource + "/docs/config.md");
  for (const char* k : {"imu.path", "initial.attitude_rpy", "initial.static_duration",
                        "ekf.stationary.gyro_rms_max", "truth.path", "imunoise.arw",
                        "ekf.stationary", "installation.wheel_radius"})
    EXPECT_TRUE(keys.count(k)) << k;
  EXPECT_FALSE(keys.count("initial.attitude"));
}

TEST(ConfigKeys, ScannerFindsAKeyThatDoesNotExist) {
  const std::set<std::string> keys = DocumentedKeys(kSource + "/docs/config.md");
  const auto found =
      KeyMentions("throw InputError(f, \"key initial.static_duration\",\n"
                  "  \"configure initial.attitude (roll, pitch, yaw) or read imu.bin\");\n");
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].second, "initial.static_duration");
  EXPECT_EQ(found[1].second, "initial.attitude");
  EXPECT_EQ(found[1].first, 2);
  EXPECT_TRUE(keys.count(found[0].second));
  EXPECT_FALSE(keys.count(found[1].second));
}

TEST(ConfigKeys, EveryKeyNamedInTheSourcesExists) {
  const std::set<std::string> keys = DocumentedKeys(kSource + "/docs/config.md");
  ASSERT_GT(keys.size(), 50u) << "docs/config.md was not parsed";
  std::size_t files = 0, mentions = 0;
  for (const auto& [path, text] : Sources()) {
    ++files;
    for (const auto& [line, name] : KeyMentions(text)) {
      ++mentions;
      EXPECT_TRUE(keys.count(name)) << path << ":" << line << ": '" << name
                                    << "' is not a key of docs/config.md";
    }
  }
  EXPECT_GT(files, 20u);
  EXPECT_GT(mentions, 5u);
}

// The smoother and calibration sections, both ways: each is read by its
// option readers only (wheelins_run, wheelins_calibrate and the benchmarks
// pass root.Child("smoother") / root.Child("calibration") to them).
TEST(ConfigKeys, SmootherAndCalibrationKeysAreReadIffDocumented) {
  const std::set<std::string> keys = DocumentedKeys(kSource + "/docs/config.md");
  const auto sources = Sources();
  const std::vector<std::pair<std::string, std::vector<std::string>>> readers = {
      {"smoother", {"ReadSmootherOptions", "ReadWindowOptions"}},
      {"calibration", {"ReadCalibrationOptions"}}};
  for (const auto& [section, functions] : readers) {
    std::set<std::string> read;
    for (const std::string& f : functions) {
      const std::set<std::string> k = KeysReadBy(sources, f);
      EXPECT_GE(k.size(), 4u) << f << ": its reads were not found";
      read.insert(k.begin(), k.end());
    }
    const std::set<std::string> documented = DocumentedKeysOf(keys, section);
    EXPECT_GE(documented.size(), 4u) << "docs/config.md ### `" << section << "` not parsed";
    for (const std::string& k : read)
      EXPECT_TRUE(documented.count(k)) << section << "." << k
                                       << " is read but not documented in docs/config.md";
    for (const std::string& k : documented)
      EXPECT_TRUE(read.count(k)) << section << "." << k
                                 << " is documented in docs/config.md but not read";
  }
}

// The two-way check fails on a key read but not documented and on one
// documented but not read.
TEST(ConfigKeys, ReaderScanFindsTheKeysOfAReader) {
  const std::vector<std::pair<std::string, std::string>> sources = {
      {"a.cc", "Options ReadToyOptions(const ConfigReader& c) {\n  Options o;\n"
               "  o.x = c.Number(\"loss_scale\", 1.0, 0.0, 2.0);\n"
               "  o.y = c.Bool(\"not_a_key\", false);\n  return o;\n}\n"
               "void Other(const ConfigReader& c) { c.Number(\"window\", 1.0); }\n"}};
  const std::set<std::string> read = KeysReadBy(sources, "ReadToyOptions");
  EXPECT_EQ(read, (std::set<std::string>{"loss_scale", "not_a_key"}));
  const std::set<std::string> documented =
      DocumentedKeysOf(DocumentedKeys(kSource + "/docs/config.md"), "smoother");
  EXPECT_TRUE(documented.count("loss_scale"));
  EXPECT_FALSE(documented.count("not_a_key"));
  EXPECT_TRUE(documented.count("window"));
  EXPECT_FALSE(read.count("window"));
}

}  // namespace
