// Internal helpers of the readers and writers; see io_util.h.
#include "io_util.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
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

void RequireRegularFile(const std::string& path) {
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::is_directory(status)) {
    throw InputError(path, "", "is a folder, not a file");
  }
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    throw InputError(path, "", "not a regular file (a device, pipe or socket cannot be read)");
  }
}

std::string ReadFileBytes(const std::string& path) {
  RequireRegularFile(path);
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

Float64RecordReader::Float64RecordReader(const std::string& path, std::size_t fields)
    : path_(path), fields_(fields), values_(fields) {
  RequireRegularFile(path);
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw InputError(path, "", std::string("cannot open file: ") + std::strerror(errno));
  const std::size_t record_bytes = fields * sizeof(double);
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path, "", "cannot determine the file size: " + ec.message());
  records_ = static_cast<std::size_t>(size / record_bytes);
  const std::size_t rest = static_cast<std::size_t>(size % record_bytes);
  if (rest != 0) {
    std::fclose(file_);
    file_ = nullptr;
    throw InputError(path, "record " + std::to_string(records_ + 1),
                     "truncated record: " + std::to_string(rest) + " of " +
                         std::to_string(record_bytes) + " bytes (" + std::to_string(fields) +
                         " float64 per record; file size " + std::to_string(size) + " bytes)");
  }
}

Float64RecordReader::~Float64RecordReader() {
  if (file_) std::fclose(file_);
}

bool Float64RecordReader::Next(std::size_t* record, const double** values) {
  constexpr std::size_t kChunkRecords = 8192;
  if (next_ >= records_) return false;
  const std::size_t record_bytes = fields_ * sizeof(double);
  if (next_ >= chunk_first_ + chunk_count_) {
    chunk_first_ = next_;
    chunk_count_ = std::min(kChunkRecords, records_ - next_);
    chunk_.resize(chunk_count_ * record_bytes);
    if (std::fread(&chunk_[0], 1, chunk_.size(), file_) != chunk_.size()) {
      throw InputError(path_, "record " + std::to_string(next_ + 1),
                       "read error (file shortened while reading?)");
    }
  }
  DecodeFloat64LE(chunk_.data() + (next_ - chunk_first_) * record_bytes, fields_, values_.data());
  *values = values_.data();
  *record = ++next_;
  return true;
}

void ReadFloat64Records(const std::string& path, std::size_t fields,
                        const std::function<void(std::size_t, const double*)>& row) {
  Float64RecordReader reader(path, fields);
  std::size_t record = 0;
  const double* values = nullptr;
  while (reader.Next(&record, &values)) row(record, values);
}

TextTableReader::TextTableReader(const std::string& path, std::vector<std::size_t> columns,
                                 bool allow_header, ColumnNames names)
    : path_(path),
      columns_(std::move(columns)),
      allow_header_(allow_header),
      names_(std::move(names)) {
  RequireRegularFile(path);
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw InputError(path, "", std::string("cannot open file: ") + std::strerror(errno));
}

TextTableReader::~TextTableReader() {
  if (file_) std::fclose(file_);
  std::free(line_buf_);
}

bool TextTableReader::Next(std::size_t* line_out, const double** values_out,
                           std::size_t* count_out) {
  for (;;) {
    const ssize_t got = ::getline(&line_buf_, &line_cap_, file_);
    if (got < 0) {
      if (std::ferror(file_)) {
        throw InputError(path_, "line " + std::to_string(line_no_ + 1), "read error");
      }
      return false;
    }
    ++line_no_;
    const char* text = line_buf_;  // NUL-terminated
    std::size_t end = static_cast<std::size_t>(got);
    // A NUL inside the line ends it for strtod; treat the rest as not a number.
    const void* hash = std::memchr(text, '#', end);
    const std::size_t stop = hash ? static_cast<std::size_t>(static_cast<const char*>(hash) - text) : end;
    values_.clear();
    std::size_t i = 0;
    bool header = false;
    bool empty = true;
    // The first field that is not a number: reported once the line's field
    // count (hence its layout and the column's name) is known.
    std::size_t bad_column = 0;
    std::string bad_token;
    while (i < stop) {
      while (i < stop && (IsSeparator(text[i]) || text[i] == '\n')) ++i;
      if (i >= stop) break;
      std::size_t j = i;
      while (j < stop && !IsSeparator(text[j]) && text[j] != '\n') ++j;
      empty = false;
      // strtod stops at any separator, '#', newline or NUL, so parsing in
      // place is exact: the token is a number iff strtod consumed all of it.
      char* parsed_end = nullptr;
      const double v = bad_token.empty() ? std::strtod(text + i, &parsed_end) : 0.0;
      if (bad_token.empty() && parsed_end != text + j) {
        if (allow_header_ && first_content_line_ && values_.empty()) {
          header = true;
          break;
        }
        bad_column = values_.size();
        bad_token.assign(text + i, j - i);
      }
      values_.push_back(v);
      i = j;
    }
    if (!bad_token.empty()) {
      std::string name;
      for (std::size_t k = 0; k < columns_.size() && k < names_.size(); ++k)
        if (values_.size() == columns_[k] && bad_column < names_[k].size())
          name = " (" + names_[k][bad_column] + ")";
      throw InputError(path_, "line " + std::to_string(line_no_),
                       "column " + std::to_string(bad_column + 1) + name + ": not a number: '" +
                           bad_token + "'");
    }
    if (empty) continue;
    first_content_line_ = false;
    if (header) continue;
    bool ok = false;
    for (std::size_t c : columns_) ok = ok || values_.size() == c;
    if (!ok) {
      std::string expected;
      for (std::size_t c : columns_) expected += (expected.empty() ? "" : " or ") + std::to_string(c);
      throw InputError(path_, "line " + std::to_string(line_no_),
                       "expected " + expected + " columns, got " + std::to_string(values_.size()));
    }
    *line_out = line_no_;
    *values_out = values_.data();
    *count_out = values_.size();
    return true;
  }
}

void ReadTextTable(const std::string& path, const std::vector<std::size_t>& columns,
                   bool allow_header,
                   const std::function<void(std::size_t, const double*, std::size_t)>& row,
                   const ColumnNames& names) {
  TextTableReader reader(path, columns, allow_header, names);
  std::size_t line = 0, count = 0;
  const double* values = nullptr;
  while (reader.Next(&line, &values, &count)) row(line, values, count);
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
  errno = 0;
  const std::size_t written = data.empty() ? 0 : std::fwrite(data.data(), 1, data.size(), f);
  const bool flush_failed = std::fflush(f) != 0;
  const std::string reason = errno != 0 ? std::string(": ") + std::strerror(errno) : std::string();
  const bool close_failed = std::fclose(f) != 0;
  if (written != data.size() || flush_failed || close_failed) {
    throw InputError(path, "", "write failed (" + std::to_string(written) + " of " +
                                   std::to_string(data.size()) + " bytes)" + reason);
  }
}

void AppendG17(std::string* out, double x) {
  char buf[64];
  const int n = std::snprintf(buf, sizeof(buf), "%.17g", x);
  out->append(buf, static_cast<std::size_t>(n));
}

}  // namespace io_internal
}  // namespace wheelins
