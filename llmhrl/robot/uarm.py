"""A driver for the uArm Swift Pro: the block world's primitive motions as G-code on a serial
port.

The arm's firmware takes numbered commands ``#<n> <gcode>`` and answers each with
``$<n> ok ...`` (or ``$<n> E<code>``): ``G0 X Y Z F`` moves the end effector (mm, mm/min),
``M2231 V1`` / ``M2231 V0`` switch the suction pump, ``P2220`` reports the position
(``$<n> ok X150.00 Y0.00 Z50.00``). Zone coordinates and heights come from config
(``robot:`` in ``conf/env/uarm.yaml``).

Safety: every target is checked against the configured workspace before anything is sent (a
target outside it raises :class:`WorkspaceError`, and nothing moves); an arm that stops
answering raises :class:`ArmTimeout` after ``timeout`` seconds; on any error during a motion
the driver switches the pump off and parks the arm (best effort: a disconnected arm cannot
be parked, and the error says so).
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass, field

from llmhrl.envs.uarm.blocks import GRIP, MOVE_A, MOVE_C, RELEASE, WAIT


class ArmError(RuntimeError):
    """The arm refused a command, stopped answering or went away."""


class ArmTimeout(ArmError):
    pass


class WorkspaceError(ArmError):
    pass


@dataclass
class ArmConfig:
    """Where things are on the table (mm, in the arm's base frame)."""

    zones: tuple[tuple[float, float], ...] = ((200.0, -100.0), (200.0, 0.0), (200.0, 100.0))
    hover_z: float = 80.0      # travel height
    pick_z: float = 25.0       # suction cup on a block
    place_z: float = 35.0      # release height (a block on the table or in the tray)
    park: tuple[float, float, float] = (150.0, 0.0, 120.0)
    speed: float = 5000.0      # mm/min
    workspace: dict = field(default_factory=lambda: {"x": (100.0, 300.0), "y": (-200.0, 200.0),
                                                     "z": (0.0, 150.0)})
    timeout: float = 10.0      # seconds to wait for an answer


_REPLY = re.compile(r"^\$(\d+)\s+(ok|E\d+)(.*)$")
_POS = re.compile(r"X(-?[\d.]+)\s+Y(-?[\d.]+)\s+Z(-?[\d.]+)")


class UArmDriver:
    """G-code over ``port`` (a path or a pyserial URL); ``execute`` runs one primitive."""

    def __init__(self, port: str, cfg: ArmConfig | None = None, baudrate: int = 115200):
        import serial

        self.cfg = cfg or ArmConfig()
        self.port = port
        self.sent: list[str] = []  # every G-code line written, for logs and tests
        self._n = 0
        self._buf = b""
        try:
            self.serial = serial.serial_for_url(port, baudrate=baudrate, timeout=0.05)
        except (serial.SerialException, OSError) as e:
            raise ArmError(f"cannot open the arm's serial port {port}: {e}; check the cable and "
                           f"the port name (llmhrl robot run --port ...)") from None

    # -- protocol ------------------------------------------------------------------------
    def command(self, gcode: str) -> str:
        """Send one command and return the rest of its ``ok`` reply."""
        import serial

        self._n += 1
        n = self._n
        line = f"#{n} {gcode}\n"
        try:
            self.serial.write(line.encode())
            self.sent.append(gcode)
            deadline = time.monotonic() + self.cfg.timeout
            while time.monotonic() < deadline:
                chunk = self.serial.read(256)
                if not chunk:
                    continue
                self._buf += chunk
                while b"\n" in self._buf:
                    raw, self._buf = self._buf.split(b"\n", 1)
                    m = _REPLY.match(raw.decode(errors="replace").strip())
                    if m and int(m.group(1)) == n:
                        if m.group(2) != "ok":
                            raise ArmError(f"the arm refused {gcode!r}: {m.group(2)}{m.group(3)}")
                        return m.group(3).strip()
        except (serial.SerialException, OSError) as e:
            raise ArmError(f"lost the arm on {self.port} during {gcode!r}: {e}") from None
        raise ArmTimeout(f"the arm did not answer {gcode!r} within {self.cfg.timeout:g} s")

    def check(self, x: float, y: float, z: float) -> None:
        w = self.cfg.workspace
        for axis, v in (("x", x), ("y", y), ("z", z)):
            lo, hi = w[axis]
            if not lo <= v <= hi:
                raise WorkspaceError(f"target {axis}={v:g} mm is outside the safe workspace "
                                     f"[{lo:g}, {hi:g}]; fix robot.zones / heights or the workspace")

    def move(self, x: float, y: float, z: float) -> None:
        self.check(x, y, z)
        self.command(f"G0 X{x:.1f} Y{y:.1f} Z{z:.1f} F{self.cfg.speed:.0f}")

    def pump(self, on: bool) -> None:
        self.command(f"M2231 V{int(on)}")

    def position(self) -> tuple[float, float, float]:
        m = _POS.search(self.command("P2220"))
        if not m:
            raise ArmError("the arm's position report did not parse")
        return tuple(float(v) for v in m.groups())

    def zone(self) -> int:
        """The zone the arm is over, from its own position report."""
        x, y, _ = self.position()
        d = [(x - zx) ** 2 + (y - zy) ** 2 for zx, zy in self.cfg.zones]
        return int(min(range(len(d)), key=d.__getitem__))

    # -- primitives ----------------------------------------------------------------------
    def execute(self, action: int) -> None:
        """One primitive of the block world; on failure, pump off and park, then re-raise."""
        try:
            self._execute(action)
        except ArmError as e:
            parked = self.park()
            raise type(e)(f"{e} ({'the arm is parked' if parked else 'the arm could not be parked'})") from None

    def _execute(self, action: int) -> None:
        c = self.cfg
        if MOVE_A <= action <= MOVE_C:
            x, y = c.zones[action - MOVE_A]
            self.check(x, y, c.hover_z)
            self.move(x, y, c.hover_z)
        elif action in (GRIP, RELEASE):
            x, y = c.zones[self.zone()]
            z = c.pick_z if action == GRIP else c.place_z
            for target in ((x, y, c.hover_z), (x, y, z)):
                self.check(*target)  # refuse before the arm starts going down
            self.move(x, y, z)
            self.pump(action == GRIP)
            self.move(x, y, c.hover_z)
        elif action != WAIT:
            raise ValueError(f"unknown primitive {action}")

    def park(self) -> bool:
        """Pump off and move to the park position; False if the arm cannot be reached."""
        try:
            self.pump(False)
            self.move(*self.cfg.park)
            return True
        except ArmError:
            return False

    def close(self) -> None:
        self.serial.close()
