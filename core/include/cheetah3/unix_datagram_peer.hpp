// A socket connected to one peer of a unix_datagram CAN bus, to send it
// frames: the kernel resolves the peer's path once, at the connection,
// where a sendto to the path walks it at every frame (about half of a
// frame's send). The socket is not bound, so it is no node of the bus
// (nothing is sent to it); a peer that is gone refuses every frame.
#pragma once

#include <cstddef>
#include <string>

#include "cheetah3/file_descriptor.hpp"

namespace cheetah3 {

class UnixDatagramPeer {
 public:
  // Connects to the socket at `path` (std::invalid_argument for a path
  // too long for a socket address); a peer that cannot be connected to
  // (gone: ECONNREFUSED, ENOENT; or another errno) answers every Send
  // with that errno.
  explicit UnixDatagramPeer(const std::string& path);

  // Sends one datagram without blocking: 0, or the errno of the send
  // (EAGAIN, ENOBUFS: the peer's queue is full). Once the peer has
  // refused (ECONNREFUSED, ENOENT) every later send answers the same, as a
  // sendto to its path does (the kernel disconnects a socket whose peer
  // refused).
  int Send(const void* data, std::size_t size);

 private:
  FileDescriptor socket_;
  int refused_ = 0;  // the errno of a connection or send the peer refused (0: none)
};

}  // namespace cheetah3
