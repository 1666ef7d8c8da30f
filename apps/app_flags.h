// Command-line parsing shared by the programs of apps/: the usage message,
// gflags parsing, and a --help that shows the program's own flags.
//
// gflags' --help lists every flag linked in (glog's logging flags first,
// alphabetically by file), which buries the program's own. ParseAppFlags
// makes --help (and -help) behave as gflags' --helpshort: only the flags
// defined in the program's main file (apps/<program>.cc) are listed;
// --helpfull still lists every flag.
#pragma once

#include <string>

namespace wheelins {
namespace apps {

// Sets `usage` as the usage message (with a line about --helpfull) and
// parses the flags (removing them from argv). --help exits as gflags does.
void ParseAppFlags(int* argc, char*** argv, const std::string& usage);

}  // namespace apps
}  // namespace wheelins
