// Shared command-line parsing of the programs; see app_flags.h.
#include "app_flags.h"

#include <gflags/gflags.h>
#include <glog/logging.h>

#include <cstring>
#include <exception>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "wheelins/core/error.h"

namespace wheelins {
namespace apps {
namespace {
char kHelpShort[] = "--helpshort";
}  // namespace

Vec3 ParseVec3(const std::string& value, const std::string& flag) {
  Vec3 v;
  char c1 = 0, c2 = 0;
  std::istringstream is(value);
  if (!(is >> v.x() >> c1 >> v.y() >> c2 >> v.z()) || c1 != ',' || c2 != ',' || !is.eof()) {
    throw std::invalid_argument("--" + flag + ": expected 'x,y,z', got '" + value + "'");
  }
  return v;
}

void ParseAppFlags(int* argc, char*** argv, const std::string& usage) {
  static const std::string message =
      usage + "\n\n  Flags of this program are listed below; --helpfull lists every flag "
              "(glog's logging flags included).";
  gflags::SetUsageMessage(message);
  for (int i = 1; i < *argc; ++i) {
    const char* a = (*argv)[i];
    if (std::strcmp(a, "--") == 0) break;
    if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-help") == 0) (*argv)[i] = kHelpShort;
  }
  gflags::ParseCommandLineFlags(argc, argv, true);
}

int RunMain(const char* name, const std::string& usage, int argc, char** argv,
            const std::function<int()>& run) {
  ParseAppFlags(&argc, &argv, usage);
  FLAGS_logtostderr = true;
  google::InitGoogleLogging(argv[0]);
  try {
    return run();
  } catch (const InputError& e) {
    std::cerr << name << ": " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << name << ": unknown error\n";
  }
  return kExitError;
}

}  // namespace apps
}  // namespace wheelins
