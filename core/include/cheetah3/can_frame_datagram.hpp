// What one datagram of a unix_datagram CAN bus holds: one CAN FD frame
// (struct canfd_frame, 72 bytes), or one or more classic frames (struct
// can_frame, 16 bytes each, back to back: a batch, as the motor buses'
// compiled ends send a round's frames of one bus and their replies, one
// datagram, one wake-up of the reader, per bus). 72 is no multiple of 16,
// so the size alone tells which. Each frame is SocketCAN's own layout, so
// that a batch is its frames as a robot's socketcan bus carries them.
#pragma once

#include <cstddef>

namespace cheetah3 {

constexpr std::size_t kClassicFrameSize = 16;
constexpr std::size_t kFdFrameSize = 72;
// the most classic frames one datagram carries (a bus's motors' frames of a round)
constexpr std::size_t kMaxFramesPerDatagram = 64;
constexpr std::size_t kMaxDatagramSize = kMaxFramesPerDatagram * kClassicFrameSize;

// The frames a datagram of `size` bytes holds (0: no whole frames, a
// datagram of another size), each of `frame_size` bytes.
inline std::size_t FramesInDatagram(std::size_t size, std::size_t& frame_size) {
  if (size == kFdFrameSize) {
    frame_size = kFdFrameSize;
    return 1;
  }
  frame_size = kClassicFrameSize;
  if (size == 0 || size % kClassicFrameSize != 0 || size > kMaxDatagramSize) {
    return 0;
  }
  return size / kClassicFrameSize;
}

}  // namespace cheetah3
