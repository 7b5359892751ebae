#include "cheetah3/unix_datagram_peer.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <utility>

#include "cheetah3/unix_datagram_address.hpp"

namespace cheetah3 {
namespace {

bool IsRefusal(int error) { return error == ECONNREFUSED || error == ENOENT; }

}  // namespace

UnixDatagramPeer::UnixDatagramPeer(const std::string& path) {
  const sockaddr_un address = UnixDatagramAddress(path);
  fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    refused_ = errno;
    return;
  }
  if (connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    refused_ = errno;
  }
}

UnixDatagramPeer::~UnixDatagramPeer() {
  if (fd_ >= 0) {
    close(fd_);
  }
}

UnixDatagramPeer::UnixDatagramPeer(UnixDatagramPeer&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), refused_(other.refused_) {}

UnixDatagramPeer& UnixDatagramPeer::operator=(UnixDatagramPeer&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) {
      close(fd_);
    }
    fd_ = std::exchange(other.fd_, -1);
    refused_ = other.refused_;
  }
  return *this;
}

int UnixDatagramPeer::Send(const void* data, std::size_t size) {
  if (refused_ != 0) {
    return refused_;
  }
  if (send(fd_, data, size, MSG_DONTWAIT) >= 0) {
    return 0;
  }
  const int error = errno;
  if (IsRefusal(error)) {
    refused_ = error;
  }
  return error;
}

}  // namespace cheetah3
