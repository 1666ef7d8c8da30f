// Checked output files: a bounded fixed-point formatter, a buffered output
// file whose every write and close is checked, whole text files written
// checked, and an exclusive lock on an output folder (docs/formats.md,
// "Output formatting" and "Output folders"). Units and frames of what is
// written: wheelins/core/conventions.h (the writers of io.h and
// estimation/outputs.h decide the columns).
//
// Every failure (cannot open, short write, full disk, close error, folder
// locked by another run) is a wheelins::InputError naming the file and the
// system's reason (e.g. "No space left on device").
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

namespace wheelins {

// Largest number of decimals AppendFixed writes (more are clamped to this).
constexpr int kMaxFixedDecimals = 17;
// Characters AppendFixed writes at most, for any double: a sign, the 309
// integer digits of DBL_MAX (1.8e308), the point and kMaxFixedDecimals
// decimals. Non-finite values write at most 4 ("-inf").
constexpr std::size_t kMaxFixedIntegerDigits = 309;
constexpr std::size_t kMaxFixedChars = 1 + kMaxFixedIntegerDigits + 1 + kMaxFixedDecimals;

// Appends x with `decimals` digits after the point (clamped to
// [0, kMaxFixedDecimals]) as "%.<decimals>f" does, and returns the new end;
// writes at most kMaxFixedChars characters, so `out` must have room for
// that many. Every finite value is written in full fixed-point notation
// (1e300 with 6 decimals is 301 digits, a point and 6 zeros; -0.0 is
// "-0.000000" as printf writes it; denormals round to "0.000..." or
// "-0.000..."). Non-finite values are written as "nan", "inf", "-inf".
// While |x| 10^decimals < 2^53 and decimals <= 9 a fast integer path is used,
// which may differ from printf by one unit in the last digit when x is
// within one double rounding of a tie; beyond, std::to_chars (exact).
char* AppendFixed(char* out, double x, int decimals);

// A file written through a large buffer, every write checked.
class BufferedOutputFile {
 public:
  // Opens (truncates, or appends to with `append`) `path`. InputError naming
  // the file and the reason when it cannot be opened.
  explicit BufferedOutputFile(const std::string& path, std::size_t buffer_bytes = kDefaultBuffer,
                              bool append = false);
  // Closes; an error is logged (glog ERROR), never thrown: call Close() to
  // see it.
  ~BufferedOutputFile();
  BufferedOutputFile(const BufferedOutputFile&) = delete;
  BufferedOutputFile& operator=(const BufferedOutputFile&) = delete;

  // Room for `bytes` characters at the end of the buffered data (flushes
  // first when needed; `bytes` larger than the buffer grows it). Write at
  // most `bytes` characters from the returned pointer, then Commit(end).
  char* Reserve(std::size_t bytes);
  void Commit(const char* end);
  void Append(const char* data, std::size_t bytes);
  void Append(const std::string& text) { Append(text.data(), text.size()); }
  // Flushes and closes. InputError naming the file on a short write or a
  // close error (a full disk shows here at the latest). Idempotent.
  void Close();
  bool is_open() const { return file_ != nullptr; }
  const std::string& path() const { return path_; }

  static constexpr std::size_t kDefaultBuffer = std::size_t{1} << 22;  // 4 MiB

 private:
  void Flush();
  void Fail(const std::string& what);
  std::string path_;
  std::FILE* file_ = nullptr;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
};

// Writes `text` to `path` (truncating, or appending with `append`), checked:
// InputError naming the file and the reason when it cannot be opened,
// written or closed.
void WriteTextFile(const std::string& path, const std::string& text, bool append = false);

// The file of a program's wall-clock figures in its output folder (run,
// solve and covariance times): kept out of summary.txt and calibration.json,
// so that two runs of the same data and config write byte-identical outputs
// while this one file differs (docs/formats.md "Reproducible outputs").
constexpr const char* kTimingFile = "timing.txt";

// An exclusive advisory lock (flock) on DIR/.wheelins.lock, held for the
// lifetime of the object, so that two runs never write into one output
// folder at the same time. The folder is created if needed. When another
// process holds the lock: InputError naming the folder (and the pid written
// in the lock file by the holder). Released by the destructor or when the
// process ends, however it ends.
class OutputFolderLock {
 public:
  explicit OutputFolderLock(const std::string& dir);
  ~OutputFolderLock();
  OutputFolderLock(const OutputFolderLock&) = delete;
  OutputFolderLock& operator=(const OutputFolderLock&) = delete;
  static constexpr const char* kLockFileName = ".wheelins.lock";

 private:
  int fd_ = -1;
};

}  // namespace wheelins
