#include "cheetah3/unix_datagram_folder.hpp"

#include <fcntl.h>
#include <sys/stat.h>

namespace cheetah3 {

UnixDatagramFolder::UnixDatagramFolder(const std::string& path, std::int64_t version)
    : folder_(open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)), version_(version) {}

bool UnixDatagramFolder::Changed() const {
  struct stat status{};
  if (!folder_.valid() || fstat(folder_.get(), &status) != 0) {
    return true;
  }
  const std::int64_t version = static_cast<std::int64_t>(status.st_mtim.tv_sec) * 1000000000LL +
                               static_cast<std::int64_t>(status.st_mtim.tv_nsec);
  return version != version_;
}

}  // namespace cheetah3
