// gpt/runtime/durable_file.hpp — files the recorder writes, with every
// write, flush, sync and close checked.
//
//   LineFile    an append-only file of whole lines (the trial CSV), written
//               with write(2) through a fixed buffer. When a write fails
//               (a full disk, an I/O error) the file is cut back to its last
//               complete line, so it stays parseable and lines_written() is
//               exactly what it holds; every later call fails at once.
//   ReplaceFile a small file replaced atomically (the trial YAML): written to
//               PATH.tmp, fsync'ed, renamed over PATH, the directory
//               fsync'ed. reserve() allocates the temporary's space in
//               advance, so the final version can still be written when the
//               disk has filled up meanwhile. A failed commit removes PATH.tmp.
//
// Errors are strings naming the file, the operation and errno's text. For
// the recorder thread only (blocking I/O, allocation at construction);
// never for the control thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gpt::runtime {

class LineFile {
 public:
  static constexpr std::size_t kBufferBytes = 1u << 16;

  LineFile();
  ~LineFile();  ///< closes without reporting: call close() to know
  LineFile(const LineFile&) = delete;
  LineFile& operator=(const LineFile&) = delete;

  /// Create a new file (never replaces an existing one: O_EXCL).
  bool create(const std::string& path);
  /// Open an existing file or device for writing (e.g. /dev/full in tests).
  bool open_existing(const std::string& path);

  /// Buffer `n` bytes that end on a line boundary ('\n'); writes the buffer
  /// out first when it is full. False once the file has failed.
  bool append(const char* data, std::size_t n);
  /// write(2) everything buffered (page cache; survives a killed process).
  bool flush();
  /// flush() and fsync(2) (survives a power cut).
  bool sync();
  /// sync() and close(2). Idempotent; false if anything failed, ever.
  bool close();

  bool is_open() const noexcept { return fd_ >= 0; }
  bool failed() const noexcept { return failed_; }
  const std::string& error() const noexcept { return error_; }
  const std::string& path() const noexcept { return path_; }
  /// Complete lines that reached the file (not the ones still buffered).
  std::uint64_t lines_written() const noexcept { return lines_; }
  std::uint64_t bytes_written() const noexcept { return bytes_; }

 private:
  bool open_with(const std::string& path, int flags);
  bool fail(const char* op, int err);
  int fd_ = -1;
  bool failed_ = false;
  std::string path_, error_;
  std::vector<char> buf_;
  std::size_t used_ = 0;
  std::uint64_t lines_ = 0, bytes_ = 0;
};

class ReplaceFile {
 public:
  explicit ReplaceFile(std::string path);
  ~ReplaceFile();  ///< abandon()s a reservation not committed
  ReplaceFile(const ReplaceFile&) = delete;
  ReplaceFile& operator=(const ReplaceFile&) = delete;

  /// Create PATH.tmp holding `bytes` of allocated space (posix_fallocate).
  bool reserve(std::size_t bytes);
  /// Write `text` to PATH.tmp (into the reservation if any), fsync, rename
  /// over PATH, fsync the directory. On failure PATH is untouched and
  /// PATH.tmp removed.
  bool commit(const std::string& text);
  /// Close and remove PATH.tmp if it exists.
  void abandon() noexcept;

  const std::string& error() const noexcept { return error_; }
  const std::string& path() const noexcept { return path_; }
  std::string tmp_path() const { return path_ + ".tmp"; }

 private:
  bool fail(const std::string& what, int err);
  std::string path_, error_;
  int fd_ = -1;  ///< open PATH.tmp (a reservation), or -1
};

/// fsync(2) a directory, so the names created or renamed in it are durable.
bool sync_directory(const std::string& dir, std::string& error);

}  // namespace gpt::runtime
