// Internal helpers of the readers and writers; see io_util.h.
#include "io_util.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "wheelins/core/error.h"

namespace wheelins {
namespace io_internal {

namespace {
bool HostIsLittleEndian() {
  const std::uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

std::uint64_t ByteSwap64(std::uint64_t v) {
  std::uint64_t r = 0;
  for (int i = 0; i < 8; ++i) {
    r = (r << 8) | (v & 0xffu);
    v >>= 8;
  }
  return r;
}

bool IsSeparator(char c) { return c == ' ' || c == '\t' || c == ',' || c == '\r' || c == ';'; }

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}
}  // namespace

std::string ReadFileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path, "", std::string("cannot open file: ") + std::strerror(errno));
  }
  std::string bytes;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path, "", "cannot determine the file size");
  bytes.resize(static_cast<std::size_t>(size));
  in.seekg(0, std::ios::beg);
  if (size > 0 && !in.read(&bytes[0], size)) throw InputError(path, "", "read error");
  return bytes;
}

void DecodeFloat64LE(const char* bytes, std::size_t n, double* out) {
  static const bool little = HostIsLittleEndian();
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t u = 0;
    std::memcpy(&u, bytes + i * sizeof(double), sizeof(double));
    if (!little) u = ByteSwap64(u);
    std::memcpy(out + i, &u, sizeof(double));
  }
}

void EncodeFloat64LE(const double* values, std::size_t n, std::string* out) {
  static const bool little = HostIsLittleEndian();
  const std::size_t start = out->size();
  out->resize(start + n * sizeof(double));
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t u = 0;
    std::memcpy(&u, values + i, sizeof(double));
    if (!little) u = ByteSwap64(u);
    std::memcpy(&(*out)[start + i * sizeof(double)], &u, sizeof(double));
  }
}

void ReadFloat64Records(const std::string& path, std::size_t fields,
                        const std::function<void(std::size_t, const double*)>& row) {
  const std::string bytes = ReadFileBytes(path);
  const std::size_t record_bytes = fields * sizeof(double);
  const std::size_t whole = bytes.size() / record_bytes;
  const std::size_t rest = bytes.size() % record_bytes;
  if (rest != 0) {
    throw InputError(path, "record " + std::to_string(whole + 1),
                     "truncated record: " + std::to_string(rest) + " of " +
                         std::to_string(record_bytes) + " bytes (" + std::to_string(fields) +
                         " float64 per record; file size " + std::to_string(bytes.size()) +
                         " bytes)");
  }
  std::vector<double> values(fields);
  for (std::size_t r = 0; r < whole; ++r) {
    DecodeFloat64LE(bytes.data() + r * record_bytes, fields, values.data());
    row(r + 1, values.data());
  }
}

void ReadTextTable(const std::string& path, const std::vector<std::size_t>& columns,
                   bool allow_header,
                   const std::function<void(std::size_t, const double*, std::size_t)>& row) {
  const std::string text = ReadFileBytes(path);
  std::vector<double> values;
  std::size_t line_no = 0;
  bool first_content_line = true;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++line_no;
    // Comment start within this line only (searching the rest of the file
    // for '#' would make reading quadratic).
    const void* hash = std::memchr(text.data() + pos, '#', end - pos);
    const std::size_t stop =
        hash ? static_cast<std::size_t>(static_cast<const char*>(hash) - text.data()) : end;
    // Tokenize [pos, stop).
    values.clear();
    std::size_t i = pos;
    bool header = false;
    bool empty = true;
    while (i < stop) {
      while (i < stop && IsSeparator(text[i])) ++i;
      if (i >= stop) break;
      std::size_t j = i;
      while (j < stop && !IsSeparator(text[j])) ++j;
      empty = false;
      // strtod stops at any separator, '#' or newline, so parsing in place
      // is exact: the token is a number iff strtod consumed all of it.
      char* parsed_end = nullptr;
      const double v = std::strtod(text.c_str() + i, &parsed_end);
      if (parsed_end != text.c_str() + j) {
        const std::string token = text.substr(i, j - i);
        if (allow_header && first_content_line && values.empty()) {
          header = true;
          break;
        }
        throw InputError(path, "line " + std::to_string(line_no),
                         "column " + std::to_string(values.size() + 1) + ": not a number: '" +
                             token + "'");
      }
      values.push_back(v);
      i = j;
    }
    if (!empty) {
      first_content_line = false;
      if (!header) {
        bool ok = false;
        for (std::size_t c : columns) ok = ok || values.size() == c;
        if (!ok) {
          std::string expected;
          for (std::size_t c : columns) expected += (expected.empty() ? "" : " or ") + std::to_string(c);
          throw InputError(path, "line " + std::to_string(line_no),
                           "expected " + expected + " columns, got " +
                               std::to_string(values.size()));
        }
        row(line_no, values.data(), values.size());
      }
    }
    pos = end + 1;
  }
}

void RequireFinite(const std::string& path, const std::string& where, const double* values,
                   std::size_t n, const char* const* names) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(values[i])) {
      throw InputError(path, where,
                       "column " + std::to_string(i + 1) + " (" + names[i] +
                           "): non-finite value " + Num(values[i]));
    }
  }
}

std::FILE* OpenForWrite(const std::string& path, bool binary) {
  std::FILE* f = std::fopen(path.c_str(), binary ? "wb" : "w");
  if (!f) {
    throw InputError(path, "", std::string("cannot open for writing: ") + std::strerror(errno));
  }
  return f;
}

void WriteAndClose(std::FILE* f, const std::string& path, const std::string& data) {
  const std::size_t written = data.empty() ? 0 : std::fwrite(data.data(), 1, data.size(), f);
  const bool close_failed = std::fclose(f) != 0;
  if (written != data.size() || close_failed) {
    throw InputError(path, "", "write failed (" + std::to_string(written) + " of " +
                                   std::to_string(data.size()) + " bytes)");
  }
}

void AppendG17(std::string* out, double x) {
  char buf[64];
  const int n = std::snprintf(buf, sizeof(buf), "%.17g", x);
  out->append(buf, static_cast<std::size_t>(n));
}

}  // namespace io_internal
}  // namespace wheelins
