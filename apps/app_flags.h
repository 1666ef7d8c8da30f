// The main() shared by the programs of apps/: the usage message, gflags
// parsing, a --help that shows the program's own flags, glog to stderr, and
// one way of ending on an error (RunMain).
//
// gflags' --help lists every flag linked in (glog's logging flags first,
// alphabetically by file), which buries the program's own. ParseAppFlags
// makes --help (and -help) behave as gflags' --helpshort: only the flags
// defined in the program's main file (apps/<program>.cc) are listed;
// --helpfull still lists every flag.
#pragma once

#include <functional>
#include <string>

#include "wheelins/core/types.h"

namespace wheelins {
namespace apps {

// Sets `usage` as the usage message (with a line about --helpfull) and
// parses the flags (removing them from argv). --help exits as gflags does.
void ParseAppFlags(int* argc, char*** argv, const std::string& usage);

// The help of each program's --progress flag (wheelins/core/progress.h).
constexpr const char* kProgressFlagHelp =
    "progress on stderr (wheelins/core/progress.h): auto (a bar with ETA on a terminal, else a "
    "line every 10 %; a solver: a line per iteration), bar, lines, off";

// The value 'x,y,z' of the flag --`flag`; std::invalid_argument naming the
// flag otherwise.
Vec3 ParseVec3(const std::string& value, const std::string& flag);

// Exit status of a program ended by an exception (bad input or any error).
constexpr int kExitError = 1;

// The whole main() of a program called `name` (e.g. "wheelins_run"):
// ParseAppFlags(usage), glog to stderr, then `run` (the program, reading its
// FLAGS_*), whose return value is the exit status. An exception out of `run`
// ends the program with kExitError and one line on stderr naming the program:
//   wheelins::InputError  "<name>: <file>: <where>: <what>"
//   other std::exception  "<name>: error: <what>"
//   anything else         "<name>: unknown error"
int RunMain(const char* name, const std::string& usage, int argc, char** argv,
            const std::function<int()>& run);

}  // namespace apps
}  // namespace wheelins
