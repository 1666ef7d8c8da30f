// Checked output files and the fixed-point formatter; see
// wheelins/core/output_file.h.
#include "wheelins/core/output_file.h"

#include <fcntl.h>
#include <glog/logging.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "wheelins/core/error.h"

namespace wheelins {

namespace {
// The fast path is exact in integer arithmetic while |x| 10^d < 2^53.
constexpr double kFastLimit = 9007199254740992.0;  // 2^53
constexpr int kMaxFastDecimals = 9;
constexpr double kPow10[kMaxFastDecimals + 1] = {1e0, 1e1, 1e2, 1e3, 1e4,
                                                 1e5, 1e6, 1e7, 1e8, 1e9};
constexpr int kDecimalBase = 10;
constexpr std::uint64_t kPairBase = 100;
// "00" "01" ... "99": two digits per division.
constexpr char kDigitPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

std::string SystemReason() { return std::strerror(errno); }
}  // namespace

char* AppendFixed(char* out, double x, int decimals) {
  if (!std::isfinite(x)) {
    const char* s = std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
    const std::size_t n = std::strlen(s);
    std::memcpy(out, s, n);
    return out + n;
  }
  if (decimals < 0) decimals = 0;
  if (decimals > kMaxFixedDecimals) decimals = kMaxFixedDecimals;
  const double scaled_abs = decimals <= kMaxFastDecimals ? std::fabs(x) * kPow10[decimals] : kFastLimit;
  if (!(scaled_abs < kFastLimit)) {
    const std::to_chars_result r =
        std::to_chars(out, out + kMaxFixedChars, x, std::chars_format::fixed, decimals);
    if (r.ec != std::errc()) throw std::logic_error("AppendFixed: kMaxFixedChars too small");
    return r.ptr;
  }
  // Round half up of the scaled magnitude (exact below 2^53).
  std::uint64_t scaled = static_cast<std::uint64_t>(scaled_abs);
  if (scaled_abs - static_cast<double>(scaled) >= 0.5) ++scaled;
  // Digits from the right, at least decimals + 1 of them.
  constexpr int kDigits = 24;
  char digits[kDigits];
  char* p = digits + kDigits;
  while (scaled >= kPairBase) {
    const std::uint64_t pair = scaled % kPairBase;
    scaled /= kPairBase;
    p -= 2;
    std::memcpy(p, kDigitPairs + 2 * pair, 2);
  }
  if (scaled >= static_cast<std::uint64_t>(kDecimalBase)) {
    p -= 2;
    std::memcpy(p, kDigitPairs + 2 * scaled, 2);
  } else {
    *--p = static_cast<char>('0' + scaled);
  }
  while (digits + kDigits - p < decimals + 1) *--p = '0';
  if (std::signbit(x)) *out++ = '-';  // as printf: "-0.000" for small negatives
  const std::size_t integer_digits = static_cast<std::size_t>(digits + kDigits - p - decimals);
  std::memcpy(out, p, integer_digits);
  out += integer_digits;
  if (decimals > 0) {
    *out++ = '.';
    std::memcpy(out, p + integer_digits, static_cast<std::size_t>(decimals));
    out += decimals;
  }
  return out;
}

// ---------------------------------------------------------------------------
// BufferedOutputFile
// ---------------------------------------------------------------------------
BufferedOutputFile::BufferedOutputFile(const std::string& path, std::size_t buffer_bytes,
                                       bool append)
    : path_(path), buffer_(buffer_bytes > 0 ? buffer_bytes : kDefaultBuffer) {
  file_ = std::fopen(path.c_str(), append ? "ab" : "wb");
  if (file_ == nullptr) throw InputError(path, "", "cannot open for writing: " + SystemReason());
}

BufferedOutputFile::~BufferedOutputFile() {
  try {
    Close();
  } catch (const std::exception& e) {
    LOG(ERROR) << e.what();
  }
}

void BufferedOutputFile::Fail(const std::string& what) {
  const std::string reason = SystemReason();
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
  used_ = 0;
  throw InputError(path_, "", what + ": " + reason);
}

void BufferedOutputFile::Flush() {
  if (file_ == nullptr || used_ == 0) return;
  errno = 0;
  if (std::fwrite(buffer_.data(), 1, used_, file_) != used_) Fail("write failed (disk full?)");
  used_ = 0;
}

char* BufferedOutputFile::Reserve(std::size_t bytes) {
  if (file_ == nullptr) throw InputError(path_, "", "write after close (or after a write error)");
  if (used_ + bytes > buffer_.size()) {
    Flush();
    if (bytes > buffer_.size()) buffer_.resize(bytes);
  }
  return buffer_.data() + used_;
}

void BufferedOutputFile::Commit(const char* end) {
  const std::size_t n = static_cast<std::size_t>(end - (buffer_.data() + used_));
  if (used_ + n > buffer_.size()) {
    // A caller wrote past what it reserved: memory is already corrupt.
    throw std::logic_error("BufferedOutputFile::Commit past the reserved room: " + path_);
  }
  used_ += n;
}

void BufferedOutputFile::Append(const char* data, std::size_t bytes) {
  char* out = Reserve(bytes);
  std::memcpy(out, data, bytes);
  Commit(out + bytes);
}

void BufferedOutputFile::Close() {
  if (file_ == nullptr) return;
  Flush();
  errno = 0;
  const bool flushed = std::fflush(file_) == 0;
  if (!flushed) Fail("write failed (disk full?)");
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!closed) throw InputError(path_, "", "close failed (disk full?): " + SystemReason());
}

void WriteTextFile(const std::string& path, const std::string& text, bool append) {
  BufferedOutputFile f(path, text.size() + 1, append);
  f.Append(text);
  f.Close();
}

// ---------------------------------------------------------------------------
// OutputFolderLock
// ---------------------------------------------------------------------------
OutputFolderLock::OutputFolderLock(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir, "", "cannot create the output folder: " + ec.message());
  const std::string path = (std::filesystem::path(dir) / kLockFileName).string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(dir, "", "cannot create the lock file " + path + ": " + SystemReason());
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char holder[32] = {};
    const ssize_t n = ::pread(fd_, holder, sizeof(holder) - 1, 0);
    ::close(fd_);
    fd_ = -1;
    std::string who = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : std::string();
    while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
    if (err == EWOULDBLOCK) {
      throw InputError(dir, "",
                       "the output folder is in use by another run" +
                           (who.empty() ? std::string() : " (pid " + who + ")") + ", which holds " +
                           path + ": wait for it to end or give another --output folder");
    }
    throw InputError(dir, "", "cannot lock " + path + ": " + std::strerror(err));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) {
    if (::pwrite(fd_, pid.data(), pid.size(), 0) < 0) {
      LOG(WARNING) << path << ": cannot write the pid: " << SystemReason();
    }
  }
}

OutputFolderLock::~OutputFolderLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

}  // namespace wheelins
