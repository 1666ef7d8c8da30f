// The module boundaries (issue 18, docs/adding_a_factor.md "Where things
// live"): the smoothers stand beside the EKF, on the front end below both.
//   - smoother/ neither includes an ekf/ header nor links wheelins::ekf;
//   - frontend/ and estimation/ include and link no estimator (ekf/,
//     smoother/) and no importer;
//   - ekf/ and smoother/ include no importer.
// The includes are scanned in the sources; the link interfaces come from
// CMake at generate time (tests/module_boundaries.cmake).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

// "file:line: #include ..." of every include of `forbidden` (a path prefix
// such as "wheelins/ekf/") in the .h/.cc files under `module`.
std::vector<std::string> IncludesOf(const std::string& module, const std::string& forbidden) {
  std::vector<std::string> hits;
  const fs::path root = fs::path(WHEELINS_SOURCE_DIR) / module;
  const std::regex include("^\\s*#\\s*include\\s*[\"<]([^\">]+)[\">]");
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const std::string ext = entry.path().extension().string();
    if (!entry.is_regular_file() || (ext != ".h" && ext != ".cc")) continue;
    std::ifstream in(entry.path());
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      std::smatch m;
      if (std::regex_search(line, m, include) && m[1].str().rfind(forbidden, 0) == 0) {
        hits.push_back(fs::relative(entry.path(), WHEELINS_SOURCE_DIR).string() + ":" +
                       std::to_string(number) + ": " + line);
      }
    }
  }
  return hits;
}

// The link libraries (own and interface) of a target, as generated.
std::vector<std::string> LinksOf(const std::string& target) {
  std::ifstream in(WHEELINS_LINKS_FILE);
  EXPECT_TRUE(in.good()) << WHEELINS_LINKS_FILE;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string name;
    words >> name;
    if (name != target) continue;
    std::vector<std::string> links;
    for (std::string w; words >> w;) links.push_back(w);
    return links;
  }
  ADD_FAILURE() << "no line for target " << target << " in " << WHEELINS_LINKS_FILE;
  return {};
}

bool Links(const std::string& target, const std::string& library) {
  for (const std::string& l : LinksOf(target)) {
    if (l == library || l == "wheelins::" + library) return true;
  }
  return false;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += "\n  " + l;
  return s;
}

TEST(ModuleBoundaries, SmootherNeitherIncludesNorLinksTheEkf) {
  const std::vector<std::string> hits = IncludesOf("smoother", "wheelins/ekf/");
  EXPECT_TRUE(hits.empty()) << "smoother/ includes ekf/ headers:" << Join(hits);
  for (const char* target : {"smoother", "smoother_calibration"}) {
    EXPECT_FALSE(Links(target, "ekf")) << target << " links wheelins::ekf:" << Join(LinksOf(target));
  }
}

TEST(ModuleBoundaries, TheFrontEndAndEstimationDependOnNoEstimatorOrImporter) {
  for (const char* module : {"frontend", "estimation"}) {
    for (const char* forbidden : {"wheelins/ekf/", "wheelins/smoother/", "wheelins/importers/"}) {
      const std::vector<std::string> hits = IncludesOf(module, forbidden);
      EXPECT_TRUE(hits.empty()) << module << "/ includes " << forbidden << Join(hits);
    }
    for (const char* library : {"ekf", "smoother", "importers"}) {
      EXPECT_FALSE(Links(module, library)) << module << " links " << library;
    }
  }
}

TEST(ModuleBoundaries, NoEstimatorDependsOnAnImporter) {
  for (const char* module : {"ekf", "smoother"}) {
    const std::vector<std::string> hits = IncludesOf(module, "wheelins/importers/");
    EXPECT_TRUE(hits.empty()) << module << "/ includes importers/:" << Join(hits);
  }
  for (const char* target : {"ekf", "smoother", "smoother_calibration"}) {
    EXPECT_FALSE(Links(target, "importers")) << target << " links importers";
  }
}

// The scan itself can fail: it finds the includes a module does have.
TEST(ModuleBoundaries, TheScanSeesRealIncludesAndLinks) {
  EXPECT_FALSE(IncludesOf("ekf", "wheelins/frontend/").empty());
  EXPECT_FALSE(IncludesOf("smoother", "wheelins/frontend/").empty());
  EXPECT_TRUE(Links("ekf", "frontend"));
  EXPECT_TRUE(Links("smoother", "frontend"));
}

}  // namespace
