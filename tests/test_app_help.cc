// Every program's --help shows its own flags, not glog's (issue 12, failure
// 6: --help was buried in glog's flags). The programs are run as a user runs
// them; their paths come from the build (tests/apps.cmake).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

namespace {

std::string Output(const std::string& command) {
  std::string out;
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return out;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  pclose(p);
  return out;
}

struct App {
  const char* path;
  std::vector<std::string> own_flags;
};

TEST(AppHelp, HelpListsTheProgramsOwnFlagsOnly) {
  const std::vector<App> apps = {
      {WHEELINS_SCORE_BIN, {"-estimate", "-truth", "-align", "-truth_point"}},
      {WHEELINS_RUN_BIN, {"-config", "-estimator", "-output"}},
      {WHEELINS_IMPORT_WID_BIN, {"-trial", "-imu", "-radius", "-align_only"}},
      {WHEELINS_SIMULATE_BIN, {}},
  };
  for (const App& app : apps) {
    for (const char* help : {"--help", "-help"}) {
      const std::string out = Output(std::string(app.path) + " " + help);
      for (const std::string& flag : app.own_flags)
        EXPECT_NE(out.find(flag + " ("), std::string::npos) << app.path << " " << help << ":\n" << out;
      // glog's flags (logging.cc) are not listed; --helpfull is pointed to.
      EXPECT_EQ(out.find("-logtostderr"), std::string::npos) << app.path << ":\n" << out;
      EXPECT_EQ(out.find("-minloglevel"), std::string::npos) << app.path;
      EXPECT_NE(out.find("--helpfull"), std::string::npos) << app.path << ":\n" << out;
    }
    // --helpfull still lists everything.
    EXPECT_NE(Output(std::string(app.path) + " --helpfull").find("-logtostderr"),
              std::string::npos)
        << app.path;
  }
}

}  // namespace
