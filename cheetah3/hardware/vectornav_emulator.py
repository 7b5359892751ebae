"""An emulated VectorNav on a pseudo-terminal: the serial port a host opens
as it would open the real IMU's (`hardware.imu_port`).

It creates a pty, puts both ends in raw mode (no line discipline may touch
the binary packets), and links the terminal's name at `link` (a stable path
a scenario can name; the pty's own /dev/pts/N changes from run to run).
`send(sample)` writes one packet of the Cheetah 3's binary output
(cheetah3.hardware.vectornav) for a robot IMU sample; when nobody reads and
the terminal's buffer is full, the packet is lost, as on a UART whose host
stopped reading.
"""

from __future__ import annotations

import contextlib
import os
import tty
from pathlib import Path

import numpy as np

from cheetah3.hardware.vectornav import packet_from_robot_sample


class EmulatedVectorNav:
    """See the module docstring."""

    def __init__(self, link: str | Path):
        self.link = Path(link)
        self._controller, self._terminal = os.openpty()
        tty.setraw(self._controller)
        tty.setraw(self._terminal)
        os.set_blocking(self._controller, False)
        self.port = os.ttyname(self._terminal)
        self.link.parent.mkdir(parents=True, exist_ok=True)
        with contextlib.suppress(FileNotFoundError):
            self.link.unlink()
        self.link.symlink_to(self.port)
        self.packets = 0
        self.lost_packets = 0

    def send(self, sample: np.ndarray) -> None:
        """Writes the packet of one robot IMU sample (10)."""
        try:
            os.write(self._controller, packet_from_robot_sample(np.asarray(sample, dtype=float)))
            self.packets += 1
        except BlockingIOError:
            self.lost_packets += 1

    def close(self) -> None:
        with contextlib.suppress(OSError):
            if self.link.is_symlink() and os.readlink(self.link) == self.port:
                self.link.unlink()
        for descriptor in (self._controller, self._terminal):
            with contextlib.suppress(OSError):
                os.close(descriptor)


__all__ = ["EmulatedVectorNav"]
