#include "wheelins/importers/csv_util.h"

#include <cerrno>
#include <cstdlib>

namespace wheelins {
namespace importers {
namespace {
std::string Trim(const std::string& s) {
  const char* blanks = " \t\r\n";
  const auto b = s.find_first_not_of(blanks);
  if (b == std::string::npos) return std::string();
  const auto e = s.find_last_not_of(blanks);
  return s.substr(b, e - b + 1);
}
}  // namespace

std::vector<std::string> SplitCsvLine(const std::string& line, char sep) {
  std::vector<std::string> fields;
  std::string::size_type start = 0;
  while (true) {
    const auto pos = line.find(sep, start);
    if (pos == std::string::npos) {
      fields.push_back(Trim(line.substr(start)));
      break;
    }
    fields.push_back(Trim(line.substr(start, pos - start)));
    start = pos + 1;
  }
  if (fields.size() > 1 && fields.back().empty()) fields.pop_back();
  return fields;
}

bool ParseDouble(const std::string& field, double* value) {
  const std::string f = Trim(field);
  if (f.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(f.c_str(), &end);
  if (end != f.c_str() + f.size()) return false;
  *value = v;
  return true;
}

int ColumnIndex(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

}  // namespace importers
}  // namespace wheelins
