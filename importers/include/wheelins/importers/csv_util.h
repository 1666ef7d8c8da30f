// Small helpers shared by the CSV readers of this module: splitting a line,
// trimming, and strict number parsing (the whole field must be a number;
// "NaN", "inf", "Infinity" parse as non-finite doubles and are reported as
// such by the callers).
#pragma once

#include <string>
#include <vector>

namespace wheelins {
namespace importers {

// Splits on `sep`, trims spaces/tabs/CR of each field, and removes ONE empty
// last field (the trailing comma of DOT rows).
std::vector<std::string> SplitCsvLine(const std::string& line, char sep);

// Parses the whole of `field` as a double (leading/trailing blanks allowed).
// Returns false if it is empty or not entirely a number.
bool ParseDouble(const std::string& field, double* value);

// Index of the column named `name` in `header`, or -1.
int ColumnIndex(const std::vector<std::string>& header, const std::string& name);

}  // namespace importers
}  // namespace wheelins
