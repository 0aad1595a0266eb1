// Files that survive faults: an append-only file whose records are never torn, whole-file
// replacement that leaves either the old or the new file (never a mix), and a free-space check.
//
// Every failure throws OutputError with one line naming the file and the system's reason.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace granrheo::io {

class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// 64-bit FNV-1a: the checksum of checkpoints and the fingerprint of an output file's prefix.
inline constexpr std::uint64_t kFnvOffset = 14695981039346656037ull;
inline constexpr std::uint64_t kFnvPrime = 1099511628211ull;

constexpr std::uint64_t fnv1a(std::string_view bytes, std::uint64_t hash = kFnvOffset) {
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= kFnvPrime;
  }
  return hash;
}

// How far an output file had been written, and what it held: its length and the FNV-1a hash
// of those bytes. A checkpoint records one per file; a resumed run cuts the file back to it.
struct FileMark {
  std::int64_t bytes = 0;
  std::uint64_t hash = kFnvOffset;
};

// An append-only file of whole records (CSV rows, trajectory frames). Records are buffered and
// handed to write() only whole; if a write fails part-way (disk full, file size limit), the
// file is cut back to its last complete record before the error is thrown, so it never ends in
// a torn record.
class AppendOnlyFile {
 public:
  // Creates `path` (truncating an existing file).
  explicit AppendOnlyFile(const std::string& path);
  // Opens the existing `path` and cuts it back to `mark.bytes`; the caller has checked the
  // prefix (read_prefix) beforehand.
  AppendOnlyFile(const std::string& path, const FileMark& mark);
  ~AppendOnlyFile();
  AppendOnlyFile(const AppendOnlyFile&) = delete;
  AppendOnlyFile& operator=(const AppendOnlyFile&) = delete;

  // Buffers one record; writes the buffer out when it holds `kBufferBytes` or more.
  void append(std::string_view record);
  // Writes out the buffered records.
  void flush();
  // flush() and fsync: the records so far are on disk.
  void sync();
  // Everything appended so far (written out or buffered).
  const FileMark& mark() const { return mark_; }
  const std::string& path() const { return path_; }

  static constexpr std::size_t kBufferBytes = 1 << 16;

 private:
  [[noreturn]] void fail(const char* what, int error_number);

  int fd_ = -1;
  std::string path_;
  std::string buffer_;
  std::int64_t written_bytes_ = 0;  // on the file, all complete records
  FileMark mark_;
};

// The first `bytes` bytes of `path`; throws OutputError if the file is missing or shorter.
std::string read_prefix(const std::string& path, std::int64_t bytes);

// The whole file.
std::string read_whole_file(const std::string& path);

// Replaces `path` by `contents` atomically: a temporary file in the same directory is written
// and fsynced, renamed over `path`, and the directory is fsynced. At every instant `path` is
// either the complete old file or the complete new one; if anything fails, the old file is
// left as it was and the temporary file is removed.
void write_file_atomically(const std::string& path, std::string_view contents);

// Bytes available to an unprivileged writer on the file system holding `dir`.
std::uint64_t free_bytes(const std::string& dir);

// Creates and removes a probe file in `dir`: throws OutputError naming the reason if `dir`
// cannot be written (read-only file system, permissions, not a directory).
void check_writable(const std::string& dir);

}  // namespace granrheo::io
