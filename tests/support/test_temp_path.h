// A file path in the test temporary directory that belongs to the running
// test alone. ctest runs every test of a binary as its own process, two or
// more at a time (gtest_discover_tests, ctest -j), so a file named only by
// its binary ("log.txt") is shared by concurrent tests and one test can read
// what another wrote.
#pragma once

#include <gtest/gtest.h>

#include <string>

namespace wheelins {
namespace test {

inline std::string TestTempPath(const std::string& name) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string test =
      info ? std::string(info->test_suite_name()) + "." + info->name() : std::string("no_test");
  return ::testing::TempDir() + "wheelins_" + test + "_" + name;
}

}  // namespace test
}  // namespace wheelins
