// Internal text helpers of the configuration readers (not installed):
// config_reader.cc (ConfigReader) and run_config.cc (LoadRunConfig).
#pragma once

#include <sstream>
#include <string>

namespace wheelins {
namespace config_internal {

// `s` without leading and trailing blanks (space, tab, CR, LF).
inline std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// "[lo, hi]" for the range in an error message.
inline std::string FormatRange(double lo, double hi) {
  std::ostringstream os;
  os << "[" << lo << ", " << hi << "]";
  return os.str();
}

}  // namespace config_internal
}  // namespace wheelins
