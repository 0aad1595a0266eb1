#include "io/durable_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace granrheo::io {

namespace {

std::string reason(int error_number) { return std::strerror(error_number); }

// write() until everything is written; returns the bytes written and sets `error_number` on a
// failure (0 when all was written).
std::size_t write_all(int fd, std::string_view bytes, int& error_number) {
  std::size_t done = 0;
  error_number = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      error_number = errno;
      return done;
    }
    if (n == 0) {
      error_number = ENOSPC;
      return done;
    }
    done += static_cast<std::size_t>(n);
  }
  return done;
}

// Closes a descriptor when the scope is left.
class Descriptor {
 public:
  explicit Descriptor(int fd) : fd_(fd) {}
  ~Descriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  int get() const { return fd_; }
  // Closes now and reports close()'s error (a deferred write error surfaces there on NFS).
  int close() {
    const int result = ::close(fd_);
    fd_ = -1;
    return result;
  }

 private:
  int fd_;
};

}  // namespace

AppendOnlyFile::AppendOnlyFile(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw OutputError(path + ": cannot write: " + reason(errno));
  buffer_.reserve(kBufferBytes);
}

AppendOnlyFile::AppendOnlyFile(const std::string& path, const FileMark& mark)
    : path_(path), written_bytes_(mark.bytes), mark_(mark) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd_ < 0) throw OutputError(path + ": cannot write: " + reason(errno));
  if (::ftruncate(fd_, mark.bytes) != 0 || ::lseek(fd_, mark.bytes, SEEK_SET) != mark.bytes) {
    const int error_number = errno;
    ::close(fd_);
    fd_ = -1;
    throw OutputError(path +
                      ": cannot cut back to the checkpoint's length: " + reason(error_number));
  }
  buffer_.reserve(kBufferBytes);
}

AppendOnlyFile::~AppendOnlyFile() {
  if (fd_ < 0) return;
  // Best effort: an error here cannot be reported; callers that need the records call sync().
  int ignored = 0;
  if (write_all(fd_, buffer_, ignored) != buffer_.size()) {
    [[maybe_unused]] const int cut = ::ftruncate(fd_, written_bytes_);
  }
  ::close(fd_);
}

void AppendOnlyFile::append(std::string_view record) {
  buffer_.append(record);
  mark_.bytes += static_cast<std::int64_t>(record.size());
  mark_.hash = fnv1a(record, mark_.hash);
  if (buffer_.size() >= kBufferBytes) flush();
}

void AppendOnlyFile::flush() {
  if (buffer_.empty()) return;
  int error_number = 0;
  const std::size_t done = write_all(fd_, buffer_, error_number);
  if (done != buffer_.size()) {
    // Cut the partial write off: the file keeps only whole records.
    [[maybe_unused]] const int cut = ::ftruncate(fd_, written_bytes_);
    [[maybe_unused]] const off_t back = ::lseek(fd_, written_bytes_, SEEK_SET);
    buffer_.clear();
    fail("write failed", error_number);
  }
  written_bytes_ += static_cast<std::int64_t>(done);
  buffer_.clear();
}

void AppendOnlyFile::sync() {
  flush();
  if (::fsync(fd_) != 0) fail("fsync failed", errno);
}

void AppendOnlyFile::fail(const char* what, int error_number) {
  throw OutputError(path_ + ": " + what + ": " + reason(error_number));
}

std::string read_prefix(const std::string& path, std::int64_t bytes) {
  Descriptor fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) throw OutputError(path + ": cannot read: " + reason(errno));
  std::string text(static_cast<std::size_t>(bytes), '\0');
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::read(fd.get(), text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw OutputError(path + ": cannot read: " + reason(errno));
    if (n == 0) {
      throw OutputError(path + ": has " + std::to_string(done) +
                        " bytes, the checkpoint recorded " + std::to_string(bytes));
    }
    done += static_cast<std::size_t>(n);
  }
  return text;
}

std::string read_whole_file(const std::string& path) {
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  if (error) throw OutputError(path + ": cannot read: " + error.message());
  return read_prefix(path, static_cast<std::int64_t>(size));
}

void write_file_atomically(const std::string& path, std::string_view contents) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const std::string temporary = path + ".tmp";
  auto fail = [&](const std::string& what, int error_number) {
    ::unlink(temporary.c_str());
    throw OutputError(path + ": " + what + ": " + reason(error_number));
  };
  {
    Descriptor fd(::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
    if (fd.get() < 0) fail("cannot write", errno);
    int error_number = 0;
    if (write_all(fd.get(), contents, error_number) != contents.size()) {
      fail("write failed", error_number);
    }
    if (::fsync(fd.get()) != 0) fail("fsync failed", errno);
    if (fd.close() != 0) fail("write failed", errno);
  }
  if (::rename(temporary.c_str(), path.c_str()) != 0) fail("cannot rename into place", errno);
  // The rename itself is durable only once the directory is synced.
  const std::string dir = target.has_parent_path() ? target.parent_path().string() : ".";
  Descriptor dir_fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (dir_fd.get() < 0 || ::fsync(dir_fd.get()) != 0) {
    throw OutputError(path + ": cannot sync its directory: " + reason(errno));
  }
}

std::uint64_t free_bytes(const std::string& dir) {
  struct statvfs info {};
  if (::statvfs(dir.c_str(), &info) != 0) {
    throw OutputError(dir + ": cannot query free space: " + reason(errno));
  }
  return static_cast<std::uint64_t>(info.f_bavail) * static_cast<std::uint64_t>(info.f_frsize);
}

void check_writable(const std::string& dir) {
  const std::string probe = (std::filesystem::path(dir) / ".granrheo-write-probe").string();
  Descriptor fd(::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (fd.get() < 0) throw OutputError(dir + ": cannot write: " + reason(errno));
  int error_number = 0;
  const bool written = write_all(fd.get(), "probe\n", error_number) == 6;
  fd.close();
  ::unlink(probe.c_str());
  if (!written) throw OutputError(dir + ": cannot write: " + reason(error_number));
}

}  // namespace granrheo::io
