#include "lwr/sim/durable_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace lwr::sim {

namespace {

std::runtime_error writeError(const std::string& path) {
  return std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
}

}  // namespace

bool writeAll(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

void writeFileAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw writeError(tmp);
  const bool written = writeAll(fd, content.data(), content.size()) && ::fsync(fd) == 0;
  const bool closed = ::close(fd) == 0;
  if (!written || !closed || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::runtime_error e = writeError(path);
    std::remove(tmp.c_str());
    throw e;
  }
}

LineFile::LineFile(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw writeError(path);
  buffer_ = ::open_memstream(&data_, &size_);
  if (buffer_ == nullptr) {
    ::close(fd_);
    throw writeError(path);
  }
}

LineFile::~LineFile() {
  writePending();  // a destructor cannot report: a failed last write leaves whole lines only
  std::fclose(buffer_);
  std::free(data_);
  ::close(fd_);
}

void LineFile::endLine() {
  if (std::ftell(buffer_) >= static_cast<long>(kFlushBytes)) writePending();
}

void LineFile::writePending() {
  std::fflush(buffer_);  // data_ / size_ now hold every line formatted so far
  if (size_ > 0 && !writeAll(fd_, data_, size_)) {
    std::fprintf(stderr, "lwr_sim: %s: write failed: %s\n", path_.c_str(), std::strerror(errno));
  }
  std::rewind(buffer_);
}

}  // namespace lwr::sim
