// Checked files of the recorder; see gpt/runtime/durable_file.hpp.
#include "gpt/runtime/durable_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace gpt::runtime {

namespace {

std::string errno_text(int err) { return std::strerror(err); }

/// write(2) all of [p, p+n) at the file offset; returns the bytes written
/// and sets err when fewer than n.
std::size_t write_all(int fd, const char* p, std::size_t n, int& err) {
  std::size_t done = 0;
  err = 0;
  while (done < n) {
    const ssize_t w = ::write(fd, p + done, n - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    if (w == 0) {  // no progress and no error: treat as a full device
      err = ENOSPC;
      break;
    }
    done += static_cast<std::size_t>(w);
  }
  return done;
}

}  // namespace

// ---------------------------------------------------------------- LineFile

LineFile::LineFile() : buf_(kBufferBytes) {}

LineFile::~LineFile() {
  if (fd_ >= 0) ::close(fd_);
}

bool LineFile::open_with(const std::string& path, int flags) {
  path_ = path;
  fd_ = ::open(path.c_str(), flags | O_WRONLY | O_CLOEXEC, 0644);
  if (fd_ < 0) return fail("cannot create", errno);
  return true;
}

bool LineFile::create(const std::string& path) { return open_with(path, O_CREAT | O_EXCL); }
bool LineFile::open_existing(const std::string& path) { return open_with(path, 0); }

bool LineFile::fail(const char* op, int err) {
  if (!failed_) {
    failed_ = true;
    error_ = path_ + ": " + op + ": " + errno_text(err);
  }
  used_ = 0;
  return false;
}

bool LineFile::append(const char* data, std::size_t n) {
  if (failed_ || fd_ < 0) return false;
  if (n > buf_.size()) return fail("line longer than the write buffer", EMSGSIZE);
  if (used_ + n > buf_.size() && !flush()) return false;
  std::memcpy(buf_.data() + used_, data, n);
  used_ += n;
  return true;
}

bool LineFile::flush() {
  if (failed_ || fd_ < 0) return false;
  if (used_ == 0) return true;
  int err = 0;
  const std::size_t w = write_all(fd_, buf_.data(), used_, err);
  if (w == used_) {
    bytes_ += w;
    lines_ += static_cast<std::uint64_t>(std::count(buf_.data(), buf_.data() + w, '\n'));
    used_ = 0;
    return true;
  }
  // Keep only the complete lines of what reached the file; cut the rest off
  // so the file ends on a line boundary.
  const char* b = buf_.data();
  std::size_t keep = w;
  while (keep > 0 && b[keep - 1] != '\n') --keep;
  bytes_ += keep;
  lines_ += static_cast<std::uint64_t>(std::count(b, b + keep, '\n'));
  fail("write", err);
  if (keep < w && ::ftruncate(fd_, static_cast<off_t>(bytes_)) != 0) {
    error_ += "; cannot cut the partial line: " + errno_text(errno);
  }
  return false;
}

bool LineFile::sync() {
  if (!flush()) return false;
  if (::fsync(fd_) != 0) return fail("fsync", errno);
  return true;
}

bool LineFile::close() {
  if (fd_ < 0) return !failed_;
  bool ok = sync();
  if (::close(fd_) != 0 && ok) ok = fail("close", errno);
  fd_ = -1;
  return ok && !failed_;
}

// ---------------------------------------------------------------- ReplaceFile

ReplaceFile::ReplaceFile(std::string path) : path_(std::move(path)) {}

ReplaceFile::~ReplaceFile() { abandon(); }

bool ReplaceFile::fail(const std::string& what, int err) {
  error_ = what + ": " + errno_text(err);
  abandon();
  return false;
}

void ReplaceFile::abandon() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
    ::unlink(tmp_path().c_str());
  }
}

bool ReplaceFile::reserve(std::size_t bytes) {
  abandon();
  const std::string tmp = tmp_path();
  fd_ = ::open(tmp.c_str(), O_CREAT | O_TRUNC | O_WRONLY | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    error_ = tmp + ": cannot create: " + errno_text(errno);
    return false;
  }
  const int r = ::posix_fallocate(fd_, 0, static_cast<off_t>(bytes));
  if (r != 0) return fail(tmp + ": cannot reserve " + std::to_string(bytes) + " bytes", r);
  return true;
}

bool ReplaceFile::commit(const std::string& text) {
  const std::string tmp = tmp_path();
  if (fd_ < 0) {
    fd_ = ::open(tmp.c_str(), O_CREAT | O_TRUNC | O_WRONLY | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      error_ = tmp + ": cannot create: " + errno_text(errno);
      return false;
    }
  }
  if (::lseek(fd_, 0, SEEK_SET) != 0) return fail(tmp + ": seek", errno);
  int err = 0;
  if (write_all(fd_, text.data(), text.size(), err) != text.size()) return fail(tmp + ": write", err);
  if (::ftruncate(fd_, static_cast<off_t>(text.size())) != 0) return fail(tmp + ": truncate", errno);
  if (::fsync(fd_) != 0) return fail(tmp + ": fsync", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    error_ = tmp + ": close: " + errno_text(e);
    return false;
  }
  if (::rename(tmp.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    error_ = "cannot rename " + tmp + " to " + path_ + ": " + errno_text(e);
    return false;
  }
  std::string dir = std::filesystem::path(path_).parent_path().string();
  if (dir.empty()) dir = ".";
  return sync_directory(dir, error_);
}

bool sync_directory(const std::string& dir, std::string& error) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    error = dir + ": cannot open directory: " + errno_text(errno);
    return false;
  }
  const bool ok = ::fsync(fd) == 0;
  const int e = errno;
  ::close(fd);
  if (!ok) error = dir + ": fsync of the directory: " + errno_text(e);
  return ok;
}

}  // namespace gpt::runtime
