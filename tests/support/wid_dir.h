// Where the tests find the real WID recordings (docs/wid.md): the folder
// named by WHEELINS_WID_DIR, else ../shared/data/wid next to the source
// tree. They are not part of the project (no licence): a test that needs
// them starts with SKIP_WITHOUT_WID(), which skips it with a message.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace wheelins {
namespace test_support {

inline std::string WidDir() {
  const char* env = std::getenv("WHEELINS_WID_DIR");
  return env ? std::string(env) : std::string(WHEELINS_SOURCE_DIR) + "/../shared/data/wid";
}

}  // namespace test_support
}  // namespace wheelins

#define SKIP_WITHOUT_WID()                                                         \
  if (!std::filesystem::is_directory(::wheelins::test_support::WidDir() + "/trial02")) \
  GTEST_SKIP() << "WID recordings not found at " << ::wheelins::test_support::WidDir() \
               << " (set WHEELINS_WID_DIR; see docs/wid.md for where to get them)"
