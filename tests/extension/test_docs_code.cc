// The code of docs/adding_a_factor.md is compiled: every ```cpp block there
// follows a marker <!-- code: PATH#NAME --> and must equal the lines between
// the two "// [docs:NAME]" lines of PATH (a source of this test's target,
// tests/extension/). scripts/sync_doc_code.py copies the sources in.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

// The lines between the two marker lines "// [docs:name]" of `path`.
std::vector<std::string> Region(const std::string& path, const std::string& name) {
  const std::vector<std::string> lines = Lines(std::string(WHEELINS_SOURCE_DIR) + "/" + path);
  const std::string marker = "// [docs:" + name + "]";
  std::vector<std::size_t> at;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].find(marker) != std::string::npos) at.push_back(i);
  }
  if (at.size() != 2) {
    ADD_FAILURE() << path << ": expected 2 lines with " << marker << ", found " << at.size();
    return {};
  }
  return {lines.begin() + static_cast<std::ptrdiff_t>(at[0] + 1),
          lines.begin() + static_cast<std::ptrdiff_t>(at[1])};
}

TEST(DocsCode, AddingAFactorBlocksAreTheCompiledSources) {
  const std::string doc = std::string(WHEELINS_SOURCE_DIR) + "/docs/adding_a_factor.md";
  const std::vector<std::string> lines = Lines(doc);
  const std::regex marker("^<!-- code: ([^#]+)#([A-Za-z0-9_]+) -->$");
  int blocks = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i] != "```cpp") continue;
    ++blocks;
    std::smatch m;
    ASSERT_TRUE(i > 0 && std::regex_match(lines[i - 1], m, marker))
        << doc << ": line " << i + 1 << ": a ```cpp block without a <!-- code: PATH#NAME --> "
        << "marker on the line before (its code would not be compiled)";
    std::vector<std::string> block;
    std::size_t j = i + 1;
    for (; j < lines.size() && lines[j] != "```"; ++j) block.push_back(lines[j]);
    ASSERT_LT(j, lines.size()) << doc << ": line " << i + 1 << ": block not closed";
    EXPECT_EQ(Join(block), Join(Region(m[1].str(), m[2].str())))
        << doc << ": line " << i + 1 << ": the block differs from " << m[1].str() << " [docs:"
        << m[2].str() << "] (scripts/sync_doc_code.py docs/adding_a_factor.md)";
    i = j;
  }
  EXPECT_GE(blocks, 5) << "the worked example lost its code";
}

}  // namespace
