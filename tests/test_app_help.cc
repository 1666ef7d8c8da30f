// Every program's --help shows its own flags, not glog's (issue 12, failure
// 6: --help was buried in glog's flags), and every program ends on an error
// the same way (apps::RunMain): exit status 1 and a message naming the
// program. The programs are run as a user runs them; their paths come from
// the build (tests/apps.cmake).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/run_program.h"

namespace {

using wheelins::test::ProgramResult;
using wheelins::test::RunProgram;

std::string Output(const std::string& command) { return RunProgram(command).output; }

struct App {
  const char* path;
  std::vector<std::string> own_flags;
};

TEST(AppHelp, HelpListsTheProgramsOwnFlagsOnly) {
  const std::vector<App> apps = {
      {WHEELINS_SCORE_BIN, {"-estimate", "-truth", "-align", "-truth_point"}},
      {WHEELINS_RUN_BIN, {"-config", "-estimator", "-output"}},
      {WHEELINS_IMPORT_WID_BIN,
       {"-trial", "-imu", "-radius", "-align_only", "-gnss_std", "-gnss_section", "-wheels",
        "-track_width", "-wheelbase"}},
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

// An input file that does not exist: each program stops with exit status 1
// and a message that starts with its own name and names the file.
TEST(AppErrors, EveryProgramNamesItselfAndTheFile) {
  const std::string missing = "/nonexistent-wheelins-input/file.yaml";
  const std::string out = " --output " + ::testing::TempDir() + "app_errors_out";
  struct Case {
    const char* name;
    std::string command;
  };
  const std::vector<Case> cases = {
      {"wheelins_score", std::string(WHEELINS_SCORE_BIN) + " --estimate " + missing + " --truth " + missing},
      {"wheelins_run", std::string(WHEELINS_RUN_BIN) + " --config " + missing + out},
      {"wheelins_import_wid",
       std::string(WHEELINS_IMPORT_WID_BIN) + " --trial /nonexistent-wheelins-input --imu IMU2" + out},
      {"wheelins_simulate", std::string(WHEELINS_SIMULATE_BIN) + " --config " + missing + out},
      {"wheelins_calibrate", std::string(WHEELINS_CALIBRATE_BIN) + " --config " + missing + out},
  };
  for (const Case& c : cases) {
    const ProgramResult r = RunProgram(c.command);
    EXPECT_EQ(r.status, 1) << c.command << ":\n" << r.output;
    EXPECT_EQ(r.output.rfind(std::string(c.name) + ": ", 0), 0u) << c.command << ":\n" << r.output;
    EXPECT_NE(r.output.find("/nonexistent-wheelins-input"), std::string::npos)
        << c.command << ":\n" << r.output;
  }
}

}  // namespace
