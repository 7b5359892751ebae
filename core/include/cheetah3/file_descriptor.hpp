// An open file descriptor owned by one object: closed when it goes, moved
// but not copied (a socket, a watched folder).
#pragma once

namespace cheetah3 {

class FileDescriptor {
 public:
  // None (-1).
  FileDescriptor() = default;
  // Owns `fd` (-1: none, as open() and socket() answer a failure).
  explicit FileDescriptor(int fd) : fd_(fd) {}
  ~FileDescriptor();
  FileDescriptor(FileDescriptor&& other) noexcept;
  FileDescriptor& operator=(FileDescriptor&& other) noexcept;
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

}  // namespace cheetah3
