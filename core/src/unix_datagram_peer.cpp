#include "cheetah3/unix_datagram_peer.hpp"

#include <sys/socket.h>
#include <sys/un.h>

#include <cerrno>

#include "cheetah3/unix_datagram_address.hpp"

namespace cheetah3 {
namespace {

bool IsRefusal(int error) { return error == ECONNREFUSED || error == ENOENT; }

}  // namespace

UnixDatagramPeer::UnixDatagramPeer(const std::string& path) {
  const sockaddr_un address = UnixDatagramAddress(path);
  socket_ = FileDescriptor(socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0));
  if (!socket_.valid()) {
    refused_ = errno;
    return;
  }
  if (connect(socket_.get(), reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
    refused_ = errno;
  }
}

int UnixDatagramPeer::Send(const void* data, std::size_t size) {
  if (refused_ != 0) {
    return refused_;
  }
  if (send(socket_.get(), data, size, MSG_DONTWAIT) >= 0) {
    return 0;
  }
  const int error = errno;
  if (IsRefusal(error)) {
    refused_ = error;
  }
  return error;
}

}  // namespace cheetah3
