// Shared by the libFuzzer targets of fuzz/ (docs/fuzzing.md): the readers
// take file paths, so each target writes its input into an in-memory file
// (memfd, no disk I/O) and hands the reader "/proc/self/fd/N". A reader may
// reject an input only with wheelins::InputError (wheelins/core/error.h);
// any other exception escapes, aborts and is reported by libFuzzer as a crash.
// fuzz_init.cc (linked into every target) silences the readers' logging.
// Conventions: wheelins/core/conventions.h (the readers convert units).
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "wheelins/core/error.h"

namespace wheelins {
namespace fuzz {

// One in-memory file, rewritten for every input.
class MemoryFile {
 public:
  explicit MemoryFile(const char* name) : fd_(memfd_create(name, 0)) {
    if (fd_ < 0) {
      std::perror("memfd_create");
      std::abort();
    }
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;

  // Replaces the file's content with data[0, size); returns its path.
  const std::string& Write(const std::uint8_t* data, std::size_t size) {
    if (ftruncate(fd_, 0) != 0) std::abort();
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = pwrite(fd_, data + done, size - done, static_cast<off_t>(done));
      if (n <= 0) std::abort();
      done += static_cast<std::size_t>(n);
    }
    return path_;
  }
  const std::string& path() const { return path_; }

 private:
  int fd_;
  std::string path_;
};

// Runs `read`; an InputError is the documented rejection of bad input.
template <typename Read>
void ExpectOnlyInputError(Read&& read) {
  try {
    read();
  } catch (const InputError&) {
  }
}

}  // namespace fuzz
}  // namespace wheelins
