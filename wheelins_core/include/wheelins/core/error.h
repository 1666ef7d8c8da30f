// Errors for bad input: every message names the file, the record or line and
// the key or column, so that a user can find and fix the input.
#pragma once

#include <stdexcept>
#include <string>

namespace wheelins {

class InputError : public std::runtime_error {
 public:
  // file: path of the input; where: "line 12", "record 5", "key imunoise.arw"
  // (may be empty); what: what is wrong.
  InputError(const std::string& file, const std::string& where, const std::string& what)
      : std::runtime_error(Format(file, where, what)), file_(file), where_(where) {}
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }

 private:
  static std::string Format(const std::string& file, const std::string& where,
                            const std::string& what) {
    std::string s = file.empty() ? std::string("<input>") : file;
    if (!where.empty()) s += ": " + where;
    return s + ": " + what;
  }
  std::string file_;
  std::string where_;
};

}  // namespace wheelins
