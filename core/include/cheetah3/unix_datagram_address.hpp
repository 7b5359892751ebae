// The address of a unix_datagram CAN bus's peer socket (python-can's
// unix_datagram interface: one datagram socket per node, a path each).
#pragma once

#include <sys/un.h>

#include <string>

namespace cheetah3 {

// The socket address of `path`; throws std::invalid_argument naming the path
// when it does not fit in sockaddr_un.
sockaddr_un UnixDatagramAddress(const std::string& path);

}  // namespace cheetah3
