#include "cheetah3/unix_datagram_address.hpp"

#include <sys/socket.h>

#include <cstring>
#include <stdexcept>

namespace cheetah3 {

sockaddr_un UnixDatagramAddress(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.size() >= sizeof(address.sun_path)) {
    throw std::invalid_argument("a socket path is too long: " + path);
  }
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

}  // namespace cheetah3
