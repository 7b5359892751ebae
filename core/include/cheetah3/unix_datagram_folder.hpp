// The folder of a unix_datagram CAN bus (python-can's unix_datagram
// interface: a socket file per node), watched for nodes that come and go:
// the folder is opened once, and whether it changed since its peers were
// read is one fstat of it (no path walk, no Python per round), where the
// bus's own check (refresh_peers) stats the folder's path.
#pragma once

#include <cstdint>
#include <string>

#include "cheetah3/file_descriptor.hpp"

namespace cheetah3 {

class UnixDatagramFolder {
 public:
  // Not watching: Changed() is always true.
  UnixDatagramFolder() = default;
  // Opens the folder at `path`, whose entries were read when its
  // modification time was `version` (ns since the epoch, as os.stat's
  // st_mtime_ns); a folder that cannot be opened is always changed.
  UnixDatagramFolder(const std::string& path, std::int64_t version);

  // Whether the folder's entries may differ from those read at `version`:
  // its modification time moved (a node's socket file was made or
  // removed), or it cannot be read.
  bool Changed() const;

 private:
  FileDescriptor folder_;
  std::int64_t version_ = 0;
};

}  // namespace cheetah3
