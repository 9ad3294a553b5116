"""
Closed loop: a depth frame's last byte on the depth pty to the ballast command on the pump pty.

Measured path (named in every report): the depth_driver and ballast_driver executables,
each on a real pty; between them a minimal commander process (in this file, standing in for
the mission node, on the stack's executor as the mission node is) that turns every
``depth`` reading into a ``mission/ballast_command`` (a straight line of depth), and the
safety node (buoy_control), which owns ``ballast/command`` and forwards the mission's
commands while no abort is latched: the path every mission
command takes in the graph. The abort path itself (a triggering reading to the emergency
command) needs an armed supervisor, that is a running mission and every sensor fresh, so
it is not measured here. The emulated Keller transmitter and pump controller (buoy_sim's
emulators) are served by this process on the pty masters; each pressure reply carries a
sequence number in its value, and the commander's law maps it one-to-one onto the target
volume, so the SET command read back on the pump pty names the frame it answers. Latency:
from the monotonic time after the reply's last byte was written to the time the command's
line was read.

Reference, measured in the same run: one raw DDS hop between two processes (a publisher
stamping buoy_msgs/Depth with its monotonic time, a subscriber in this process), the same
QoS. The loop takes four DDS hops and two serial ones, plus two parsers.
"""
import os
import select
import signal
import subprocess
import sys
import tempfile
import threading
import time
import tty

from buoy_drivers.protocols import ballast, keller
from buoy_msgs.msg import Depth
from buoy_sim.emulators.ballast_emulator import BallastEmulator
from buoy_sim.emulators.keller_emulator import KellerEmulator
from buoy_sim.emulators.values import PressureTruth
import rclpy
from rclpy.executors import SingleThreadedExecutor
from report import LOWER, median_p99, report

SURFACE_PRESSURE = 101325.0   # Pa; also the depth driver's atmospheric_pressure
WATER_DENSITY = 1025.0        # kg/m^3, the depth driver's water_density
GRAVITY = 9.80665             # m/s^2, the depth driver's gravity
PRESSURE_STEP = 1200.0        # Pa per sequence number (a multiple of the sensor's 60 Pa step)
SEQUENCES = 500               # sequence numbers wrap here (pressure stays below 7 bar)
VOLUME_PER_METRE = 1e-5       # m^3 per m of depth: the commander's law (1.2 mL per sequence)
SETPOINT = 30.0               # m, depth of zero ballast in the commander's law
POLL_HZ = 20.0                # the depth driver's rate
SAMPLES = 300                 # frames measured per path
WARM_UP = 20                  # frames dropped after the loop first answers (1 s)
HOP_PERIOD = 0.02             # s between raw-hop messages

COMMANDER = r"""
import sys, time, rclpy
from rclpy.executors import ExternalShutdownException
from buoy_msgs.msg import BallastCommand, Depth
from buoy_runtime.entities import LeanEntities
from buoy_runtime.node import make_executor
from rclpy.node import Node
mode, gain, setpoint, period, count = sys.argv[1], *map(float, sys.argv[2:6])
rclpy.init()
LeanNode = type('LeanNode', (LeanEntities, Node), {})   # as the mission node's entities
node = LeanNode('bench_' + mode)
try:
    if mode == 'commander':           # on the stack's executor, as the mission node spins
        command = node.create_publisher(BallastCommand, 'mission/ballast_command', 10)
        node.create_subscription(Depth, 'depth', lambda reading: command.publish(
            BallastCommand(target_volume=gain * (reading.depth - setpoint))), 10)
        executor = make_executor()
        executor.add_node(node)
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    else:                                   # hop: Depth messages stamped with monotonic time
        hop = node.create_publisher(Depth, 'bench/hop', 10)
        while hop.get_subscription_count() == 0:
            time.sleep(0.01)
        time.sleep(0.5)
        for _ in range(int(count)):
            hop.publish(Depth(depth=time.monotonic()))
            time.sleep(period)
        time.sleep(0.5)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
finally:
    node.destroy_node()
    rclpy.try_shutdown()
"""


def depth_of(sequence: int) -> float:
    """Return the depth (m) the driver computes from the pressure of ``sequence``."""
    return sequence * PRESSURE_STEP / (WATER_DENSITY * GRAVITY)


def sequence_of_target(volume: float) -> int:
    """Return the sequence number whose depth the commander turned into ``volume`` (m^3)."""
    depth = volume / VOLUME_PER_METRE + SETPOINT
    return round(depth * WATER_DENSITY * GRAVITY / PRESSURE_STEP)


class Devices:
    """
    The transmitter and the pump controller on two ptys, served by one thread.

    ``replied[s]``: monotonic time after the pressure reply of sequence ``s`` was written;
    ``commanded[s]``: monotonic time the pump's SET command answering ``s`` was read.
    """

    def __init__(self, directory: str):
        self.sequence = 0
        self.keller = KellerEmulator(values=self._truth, noise=0.0)
        self.pump = BallastEmulator()
        self.replies = keller.KellerParser(keller.ROLE_HOST)
        self.commands = ballast.BallastParser()
        self.replied, self.commanded = {}, {}
        self.first_answered = None      # the first sequence a pump command answered
        self.links, self.masters, self.slaves = {}, {}, []
        for name in ('depth', 'ballast'):
            master, slave = os.openpty()
            tty.setraw(slave)
            os.set_blocking(master, False)
            self.links[name] = os.path.join(directory, name)
            os.symlink(os.ttyname(slave), self.links[name])
            self.masters[name] = master
            self.slaves.append(slave)
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)

    def _truth(self, now):
        return PressureTruth(pressure=SURFACE_PRESSURE + self.sequence * PRESSURE_STEP)

    def _serve_depth(self, data: bytes) -> None:
        answer = self.keller.feed(data, time.monotonic())
        if not answer:
            return
        os.write(self.masters['depth'], answer)
        written = time.monotonic()
        for reply in self.replies.feed(answer):
            # P1 in bar (1..7), not the TOB1 temperature (15 degC)
            if isinstance(reply, keller.ReadChannelResponse) and 1.0 < reply.value < 10.0:
                self.replied[self.sequence] = written
                self.sequence = (self.sequence + 1) % SEQUENCES

    def _serve_pump(self, data: bytes) -> None:
        read = time.monotonic()
        for command in self.commands.feed(data):
            if isinstance(command, ballast.SetTarget):
                sequence = sequence_of_target(command.target)
                self.commanded.setdefault(sequence, read)
                if self.first_answered is None:
                    self.first_answered = sequence
        os.write(self.masters['ballast'], self.pump.feed(data, read))

    def _run(self) -> None:
        depth, pump = self.masters['depth'], self.masters['ballast']
        while not self.stop.is_set():
            readable, _, _ = select.select([depth, pump], [], [], 0.05)
            for master in readable:
                try:
                    data = os.read(master, 4096)
                except (BlockingIOError, OSError):
                    continue
                if master == depth:
                    self._serve_depth(data)
                else:
                    self._serve_pump(data)
            streamed = self.pump.poll(time.monotonic())
            if streamed:
                try:
                    os.write(pump, streamed)
                except (BlockingIOError, OSError):
                    pass

    def latencies(self) -> list:
        """
        Seconds from each reply to the command answering it (the sequences used once).

        Counted from WARM_UP frames after the first frame the loop answered: before that the
        four processes are still matching their DDS endpoints, and the first answers came
        40 to 140 ms late, which is start-up, not the loop.
        """
        if self.first_answered is None:
            return []
        first = self.first_answered + WARM_UP
        return [self.commanded[s] - self.replied[s] for s in sorted(self.replied)
                if first <= s < SEQUENCES and s in self.commanded]

    def measured(self) -> bool:
        """Whether SAMPLES frames have been replied after the warm-up."""
        return (self.first_answered is not None
                and self.sequence >= self.first_answered + WARM_UP + SAMPLES)

    def close(self) -> None:
        self.stop.set()
        self.thread.join(timeout=2.0)
        for name, link in self.links.items():
            os.unlink(link)
            os.close(self.masters[name])
        for slave in self.slaves:
            os.close(slave)


def start(*command) -> subprocess.Popen:
    """Start an executable or the commander script as its own process."""
    return subprocess.Popen([sys.executable, *command], env=os.environ.copy(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def stop(processes) -> None:
    """SIGINT each process, then wait (kill after 10 s)."""
    for process in processes:
        process.send_signal(signal.SIGINT)
    for process in processes:
        try:
            process.wait(timeout=10.0)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


def driver(executable: str, link: str, *parameters: str) -> subprocess.Popen:
    """Start a buoy_drivers executable on ``link``."""
    arguments = [item for parameter in (f'port:={link}', *parameters)
                 for item in ('-p', parameter)]
    return start('-m', 'buoy_bringup.executables', 'buoy_drivers', executable, '--ros-args',
                 *arguments)


def closed_loop() -> list:
    """Latencies (s) of the depth -> commander -> ballast path over real ptys."""
    with tempfile.TemporaryDirectory(prefix='bench-loop-') as directory:
        devices = Devices(directory)
        devices.thread.start()
        processes = [
            start('-c', COMMANDER, 'commander', str(VOLUME_PER_METRE), str(SETPOINT), '0', '0'),
            start('-m', 'buoy_bringup.executables', 'buoy_control', 'safety'),
            driver('ballast_driver', devices.links['ballast']),
            driver('depth_driver', devices.links['depth'], f'rate_hz:={POLL_HZ}',
                   f'atmospheric_pressure:={SURFACE_PRESSURE}',
                   f'water_density:={WATER_DENSITY}', f'gravity:={GRAVITY}'),
        ]
        try:
            deadline = time.monotonic() + 60.0 + SAMPLES / POLL_HZ
            while not devices.measured() and time.monotonic() < deadline:
                time.sleep(0.1)
            time.sleep(1.0)                     # the last commands still on their way
        finally:
            stop(processes)
            devices.close()
        return devices.latencies()


def raw_hop() -> list:
    """One-way latencies (s) of buoy_msgs/Depth from another process to this one."""
    rclpy.init()
    node = rclpy.create_node('bench_hop_receiver')
    received = []
    node.create_subscription(Depth, 'bench/hop', lambda message: received.append(
        time.monotonic() - message.depth), 10)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    sender = start('-c', COMMANDER, 'hop', '0', '0', str(HOP_PERIOD), str(SAMPLES + WARM_UP))
    try:
        deadline = time.monotonic() + 60.0 + SAMPLES * HOP_PERIOD
        while sender.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
    finally:
        stop([sender])
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return received[WARM_UP:]


def main() -> int:
    """Report the closed loop's median and p99 beside one raw DDS hop's."""
    path = 'depth_driver -> commander (mission stand-in) -> safety (mux) -> ballast_driver'
    print(f'closed loop, pty to pty: {path}, {SAMPLES} frames at {POLL_HZ:g} Hz', flush=True)
    loop = closed_loop()
    hop = raw_hop()
    if len(loop) < SAMPLES // 2 or len(hop) < SAMPLES // 2:
        print(f'too few samples: closed loop {len(loop)}, raw hop {len(hop)} of {SAMPLES}',
              file=sys.stderr)
        return 1
    for label, value, reference in zip(('median', 'p99'), median_p99(loop), median_p99(hop)):
        report('closed_loop', f'depth frame on pty -> ballast command on pty, {label}',
               value * 1e3, 'ms', f'raw DDS hop between two processes, {label}', reference * 1e3,
               LOWER, note=f'path: {path}; {len(loop)} loops, {len(hop)} hops')
    return 0


if __name__ == '__main__':
    sys.exit(main())
