// Shared command-line parsing of the programs; see app_flags.h.
#include "app_flags.h"

#include <gflags/gflags.h>

#include <cstring>

namespace wheelins {
namespace apps {
namespace {
char kHelpShort[] = "--helpshort";
}  // namespace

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

}  // namespace apps
}  // namespace wheelins
