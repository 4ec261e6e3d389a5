#include "amr/traffic/journal_storage.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace amr::traffic {
namespace {

core::Error os_error(const std::filesystem::path& path, const char* what) {
  return core::make_error(core::ErrorCode::io_error,
                          path.string() + ": " + what + ": " + std::strerror(errno));
}

core::Status write_all(int fd, std::string_view bytes, const std::filesystem::path& path) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      return os_error(path, "write");
    }
    done += static_cast<std::size_t>(n);
  }
  return {};
}

}  // namespace

FileJournalStorage::FileJournalStorage(std::filesystem::path path) : path_(std::move(path)) {}

FileJournalStorage::~FileJournalStorage() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

core::Status FileJournalStorage::ensure_open() {
  if (fd_ >= 0) {
    return {};
  }
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    return os_error(path_, "open");
  }
  return {};
}

core::Result<std::string> FileJournalStorage::read_all() {
  std::error_code ec;
  if (!std::filesystem::exists(path_, ec)) {
    return std::string{};
  }
  std::ifstream in(path_, std::ios::binary);
  if (!in) {
    return os_error(path_, "open for reading");
  }
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

core::Status FileJournalStorage::append(std::string_view bytes) {
  if (auto s = ensure_open(); !s) {
    return s;
  }
  if (auto s = write_all(fd_, bytes, path_); !s) {
    return s;
  }
  if (::fdatasync(fd_) != 0) {
    return os_error(path_, "fdatasync");
  }
  return {};
}

core::Status FileJournalStorage::truncate(std::size_t size) {
  if (auto s = ensure_open(); !s) {
    return s;
  }
  if (::ftruncate(fd_, static_cast<off_t>(size)) != 0) {
    return os_error(path_, "ftruncate");
  }
  if (::fsync(fd_) != 0) {
    return os_error(path_, "fsync");
  }
  return {};
}

core::Status FileJournalStorage::replace(std::string_view bytes) {
  const std::filesystem::path tmp = path_.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    return os_error(tmp, "open");
  }
  auto status = write_all(fd, bytes, tmp);
  if (status && ::fsync(fd) != 0) {
    status = os_error(tmp, "fsync");
  }
  ::close(fd);
  if (!status) {
    return status;
  }
  if (::rename(tmp.c_str(), path_.c_str()) != 0) {
    return os_error(path_, "rename");
  }
  std::filesystem::path dir = path_.parent_path();
  if (dir.empty()) {
    dir = ".";
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  // The old descriptor points at the replaced inode; reopen on the next append.
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  return {};
}

core::Status MemoryJournalStorage::append(std::string_view bytes) {
  if (fail_appends_) {
    return core::make_error(core::ErrorCode::io_error, "memory journal: append failure injected");
  }
  contents_.append(bytes);
  return {};
}

core::Status MemoryJournalStorage::truncate(std::size_t size) {
  if (size < contents_.size()) {
    contents_.resize(size);
  }
  return {};
}

core::Status MemoryJournalStorage::replace(std::string_view bytes) {
  contents_.assign(bytes);
  return {};
}

}  // namespace amr::traffic
