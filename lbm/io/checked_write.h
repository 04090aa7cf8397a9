#pragma once
// The one write mechanism of lbdem's outputs: a file is written under PATH.tmp, flushed,
// fsync'ed and closed with every result checked, then renamed into place and its folder
// fsync'ed. A failure throws WriteError "PATH: the system's reason" (strerror, e.g. "No space
// left on device") after removing the temporary file.
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace lbdem::io {

// A failed write of an output (the run cannot go on): exit status 1, one line.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "PATH: REASON" for the errno value err; with err == 0 (a library that does not set errno),
// "No space left on device" when the file system of path is full, else "write failed".
std::string writeFailure(const std::filesystem::path& path, int err);
// Whether the file system that holds path (or would hold it) has no free blocks left.
bool fileSystemFull(const std::filesystem::path& path);

// Called, when set, with every path a write of this process put in place (the run folder's
// MANIFEST, coupling/run/output_folder.h).
using WrittenHook = void (*)(const std::filesystem::path&);
inline WrittenHook& writtenHook() {
  static WrittenHook hook = nullptr;
  return hook;
}
inline void noteWritten(const std::filesystem::path& path) {
  if (WrittenHook hook = writtenHook()) hook(path);
}

// Writes text to path atomically (see above); throws WriteError.
void writeFileAtomic(const std::filesystem::path& path, const std::string& text);

// Flushes a file (or folder) written by someone else to the disk; throws WriteError.
void syncPath(const std::filesystem::path& path);

// A temporary file another writer (VTK, HDF5) completed: fsync, rename to path, fsync the
// folder; removes tmp and throws WriteError on failure.
void commitFile(const std::filesystem::path& tmp, const std::filesystem::path& path);

// Turns off (checked_write.cpp, in lbdem_io) the libraries' own error printing (VTK's output
// window, HDF5's error stack): their failures are reported as one line by the writers.
void silenceLibraryErrors();

// 64-bit FNV-1a of a file's bytes and its size; throws std::runtime_error naming the file.
struct FileDigest {
  std::uint64_t fnv1a = 0;
  std::uintmax_t bytes = 0;
};
FileDigest digestFile(const std::filesystem::path& path);
std::uint64_t fnv1a(const std::string& text, std::uint64_t hash = 14695981039346656037ull);
std::string hex64(std::uint64_t v);

// Implementations (header-only, so that every library can use them without linking lbdem_io).
namespace fs = std::filesystem;

namespace detail_write {

// The folder a path's file lies in ("." for a bare name).
inline fs::path folderOf(const fs::path& path) {
  const fs::path parent = path.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

inline void removeQuietly(const fs::path& p) {
  std::error_code ignore;
  fs::remove(p, ignore);
}

}  // namespace detail_write
using detail_write::folderOf;
using detail_write::removeQuietly;

inline bool fileSystemFull(const fs::path& path) {
  struct statvfs s {};
  return ::statvfs(folderOf(path).c_str(), &s) == 0 && s.f_bavail == 0;
}

inline std::string writeFailure(const fs::path& path, int err) {
  if (err == 0 && fileSystemFull(path)) err = ENOSPC;
  return fmt::format("{}: {}", path.string(), err ? std::strerror(err) : "write failed");
}

inline void syncPath(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw WriteError(writeFailure(path, errno));
  if (::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) {
    const int err = errno;
    ::close(fd);
    throw WriteError(writeFailure(path, err));
  }
  if (::close(fd) != 0) throw WriteError(writeFailure(path, errno));
}

inline void commitFile(const fs::path& tmp, const fs::path& path) {
  try {
    syncPath(tmp);
    if (::rename(tmp.c_str(), path.c_str()) != 0) throw WriteError(writeFailure(path, errno));
  } catch (const WriteError&) {
    removeQuietly(tmp);
    throw;
  }
  syncPath(folderOf(path));
  noteWritten(path);
}

inline void writeFileAtomic(const fs::path& path, const std::string& text) {
  const fs::path tmp = fs::path(path.string() + ".tmp");
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw WriteError(writeFailure(path, errno));
  int err = 0;
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0 && !err) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno != EINTR) err = errno;
      continue;
    }
    p += n;
    left -= std::size_t(n);
  }
  if (!err && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && !err) err = errno;
  if (err) {
    removeQuietly(tmp);
    throw WriteError(writeFailure(path, err));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    err = errno;
    removeQuietly(tmp);
    throw WriteError(writeFailure(path, err));
  }
  syncPath(folderOf(path));
  noteWritten(path);
}

inline std::uint64_t fnv1a(const std::string& text, std::uint64_t hash) {
  for (unsigned char c : text) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  return hash;
}

inline std::string hex64(std::uint64_t v) { return fmt::format("{:016x}", v); }

inline FileDigest digestFile(const fs::path& path) {
  FileDigest d;
  d.fnv1a = 14695981039346656037ull;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(fmt::format("{}: {}", path.string(), std::strerror(errno)));
  std::vector<unsigned char> buffer(1 << 20);
  for (;;) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw std::runtime_error(fmt::format("{}: {}", path.string(), std::strerror(err)));
    }
    if (n == 0) break;
    std::uint64_t h = d.fnv1a;
    for (ssize_t k = 0; k < n; ++k) {
      h ^= buffer[std::size_t(k)];
      h *= 1099511628211ull;
    }
    d.fnv1a = h;
    d.bytes += std::uintmax_t(n);
  }
  ::close(fd);
  return d;
}

}  // namespace lbdem::io
