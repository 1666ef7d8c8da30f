// Internal helpers of the readers and writers (not installed): whole-file
// reading, little-endian float64 decoding, the text-table tokenizer shared by
// every text layout of docs/formats.md, and buffered text output.
#pragma once

#include <cstddef>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace wheelins {
namespace io_internal {

// The whole file as bytes; InputError (naming the file and the system's
// reason) when it cannot be opened or read, or is a folder or another
// non-regular file (a device would never end).
std::string ReadFileBytes(const std::string& path);

// InputError naming the file when it is a folder or another non-regular file
// (a device or pipe would never end); a missing file is left to the opener.
void RequireRegularFile(const std::string& path);

// Decodes n little-endian IEEE-754 float64 starting at `bytes`.
void DecodeFloat64LE(const char* bytes, std::size_t n, double* out);
// Appends n doubles as little-endian float64 to `out`.
void EncodeFloat64LE(const double* values, std::size_t n, std::string* out);

// Reads a binary file of records of `fields` float64 each. A file whose size
// is not a whole number of records is an InputError naming the truncated
// (last) record. Calls `row(record_number (1-based), values)` per record.
void ReadFloat64Records(const std::string& path, std::size_t fields,
                        const std::function<void(std::size_t, const double*)>& row);

// Streaming form of ReadFloat64Records: the size check at open, then the
// records in chunks (memory independent of the file size).
class Float64RecordReader {
 public:
  Float64RecordReader(const std::string& path, std::size_t fields);
  ~Float64RecordReader();
  Float64RecordReader(const Float64RecordReader&) = delete;
  Float64RecordReader& operator=(const Float64RecordReader&) = delete;
  // The next record (1-based number, values valid until the next call);
  // false at the end. InputError on a read error.
  bool Next(std::size_t* record, const double** values);

 private:
  std::string path_;
  std::size_t fields_;
  std::FILE* file_ = nullptr;
  std::size_t records_ = 0;  // in the file
  std::size_t next_ = 0;     // 0-based index of the next record
  std::string chunk_;
  std::size_t chunk_first_ = 0, chunk_count_ = 0;
  std::vector<double> values_;
};

// Column names of each accepted layout, for the messages: names[i] names the
// columns[i] fields of a row of layout i. Empty (or a row of another field
// count): the message gives the column number only.
using ColumnNames = std::vector<std::vector<std::string>>;

// Streaming form of ReadTextTable (same rules), one line at a time.
class TextTableReader {
 public:
  TextTableReader(const std::string& path, std::vector<std::size_t> columns, bool allow_header,
                  ColumnNames names = {});
  ~TextTableReader();
  TextTableReader(const TextTableReader&) = delete;
  TextTableReader& operator=(const TextTableReader&) = delete;
  // The next data row (line number, values valid until the next call, count);
  // false at the end.
  bool Next(std::size_t* line, const double** values, std::size_t* count);

 private:
  std::string path_;
  std::vector<std::size_t> columns_;
  bool allow_header_;
  ColumnNames names_;
  std::FILE* file_ = nullptr;
  char* line_buf_ = nullptr;
  std::size_t line_cap_ = 0;
  std::size_t line_no_ = 0;
  bool first_content_line_ = true;
  std::vector<double> values_;
};

// Text tables: fields separated by whitespace and/or commas, '#' comments,
// blank lines skipped. If `allow_header`, the first non-empty line may be a
// header (its first field is not a number) and is skipped. Each row must have
// one of `columns` fields (InputError naming line, expected and found count);
// a field that is not a number is an InputError naming line and column
// ("column 5 (std_north)" when `names` names the row's layout).
// "nan" / "inf" parse (the caller decides about them).
// Calls `row(line_number, values, count)`.
void ReadTextTable(const std::string& path, const std::vector<std::size_t>& columns,
                   bool allow_header,
                   const std::function<void(std::size_t, const double*, std::size_t)>& row,
                   const ColumnNames& names = {});

// Throws InputError(path, "line N", "column C (<name>): non-finite value ...")
// if values[i] is not finite for any i in [0, n).
void RequireFinite(const std::string& path, const std::string& where, const double* values,
                   std::size_t n, const char* const* names);

// Opens a file for writing (truncates); InputError when it cannot.
std::FILE* OpenForWrite(const std::string& path, bool binary);
// Writes and closes; InputError on a short write or a close error.
void WriteAndClose(std::FILE* f, const std::string& path, const std::string& data);

// "%.17g" of a value (full precision, for files that must round-trip).
void AppendG17(std::string* out, double x);

}  // namespace io_internal
}  // namespace wheelins
