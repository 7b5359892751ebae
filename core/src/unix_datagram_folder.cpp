#include "cheetah3/unix_datagram_folder.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <utility>

namespace cheetah3 {

UnixDatagramFolder::UnixDatagramFolder(const std::string& path, std::int64_t version)
    : fd_(open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)), version_(version) {}

UnixDatagramFolder::~UnixDatagramFolder() {
  if (fd_ >= 0) {
    close(fd_);
  }
}

UnixDatagramFolder::UnixDatagramFolder(UnixDatagramFolder&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), version_(other.version_) {}

UnixDatagramFolder& UnixDatagramFolder::operator=(UnixDatagramFolder&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) {
      close(fd_);
    }
    fd_ = std::exchange(other.fd_, -1);
    version_ = other.version_;
  }
  return *this;
}

bool UnixDatagramFolder::Changed() const {
  struct stat status{};
  if (fd_ < 0 || fstat(fd_, &status) != 0) {
    return true;
  }
  const std::int64_t version = static_cast<std::int64_t>(status.st_mtim.tv_sec) * 1000000000LL +
                               static_cast<std::int64_t>(status.st_mtim.tv_nsec);
  return version != version_;
}

}  // namespace cheetah3
