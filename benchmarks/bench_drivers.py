"""
Driver latency: from a frame's last byte written to a pty to the message reaching a subscriber.

A fake VN-100 (this process) writes ``$VNYMR`` lines to a real pty at 100 Hz, each carrying its
sequence number in the x angular rate; the time of each write is kept. Three readers of the
same frames on the same pty, measured in this run:

1. baseline: raw pyserial reads of the line (no parsing, no ROS);
2. the driver's own layers without ROS: SerialTransport.read + Vn100Parser.feed;
3. the imu_driver executable (a separate process) publishing sensor_msgs/Imu over DDS to a
   subscriber in this process; the latency includes the read, parse, conversion and DDS.

Reports median and p99 of readers 2 and 3 beside the baseline's.
"""
import os
import random
import subprocess
import sys
import tempfile
import threading
import time
import tty

from buoy_drivers.protocols import vn100
from buoy_drivers.transport import SerialTransport
import rclpy
from rclpy.executors import SingleThreadedExecutor
from report import LOWER, median_p99, report
from sensor_msgs.msg import Imu
import serial

FRAMES = 400
WARM_UP = 20
PERIOD = 0.01          # s between frames
SEQUENCE_SCALE = 1e-3  # rad/s of x angular rate per sequence number


def frame(sequence: int) -> bytes:
    return vn100.encode(vn100.YmrMeasurement(0.0, 0.0, 0.0, (2e-5, 0.0, 4.5e-5),
                                             (0.0, 0.0, -9.80665),
                                             (sequence * SEQUENCE_SCALE, 0.0, 0.0)))


def sequence_of(rate_x: float) -> int:
    return round(rate_x / SEQUENCE_SCALE)


class FakeImu:
    """Writes numbered frames to the pty master; written[sequence]: monotonic time after."""

    def __init__(self, master: int):
        self.master = master
        self.written = {}

    def run(self, count: int) -> None:
        next_time = time.monotonic()
        for sequence in range(count):
            next_time += PERIOD
            time.sleep(max(0.0, next_time - time.monotonic()))
            os.write(self.master, frame(sequence))
            self.written[sequence] = time.monotonic()

    def drain(self, stop: threading.Event) -> None:
        """Swallow what the host writes (the driver's set-up commands)."""
        while not stop.is_set():
            try:
                os.read(self.master, 4096)
            except BlockingIOError:
                time.sleep(0.005)
            except OSError:
                return


def latencies(written: dict, received: dict) -> list:
    return [received[s] - written[s] for s in sorted(received) if s >= WARM_UP and s in written]


def run_reader(master, reader) -> tuple:
    """Write FRAMES frames while ``reader(received, stop)`` collects arrival times."""
    device = FakeImu(master)
    received, stop = {}, threading.Event()
    thread = threading.Thread(target=reader, args=(received, stop), daemon=True)
    thread.start()
    time.sleep(0.1)
    device.run(FRAMES)
    time.sleep(0.1)
    stop.set()
    thread.join(timeout=2.0)
    return latencies(device.written, received), len(received)


def raw_pyserial(link):
    def reader(received, stop):
        with serial.Serial(link, 115200, timeout=0.01) as port:
            line = b''
            while not stop.is_set():
                line += port.read(max(1, port.in_waiting))
                while b'\n' in line:
                    text, line = line.split(b'\n', 1)
                    now = time.monotonic()
                    rate_x = float(text.split(b'*')[0].split(b',')[10])
                    received[sequence_of(rate_x)] = now
    return reader


def transport_and_parser(link):
    def reader(received, stop):
        parser = vn100.Vn100Parser()
        with SerialTransport(link, 115200, timeout=0.01) as port:
            while not stop.is_set():
                data = port.read()
                if data:
                    for message in parser.feed(data):
                        received[sequence_of(message.angular_rate[0])] = time.monotonic()
    return reader


def driver_over_dds(link, master):
    env = os.environ.copy()
    env.setdefault('ROS_DOMAIN_ID', str(random.randint(1, 100)))
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.setdefault('ROS_LOG_DIR', tempfile.mkdtemp(prefix='bench-drivers-log-'))
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE',
                                           'ROS_LOG_DIR')})
    stop_drain = threading.Event()
    drain = threading.Thread(target=FakeImu(master).drain, args=(stop_drain,), daemon=True)
    drain.start()
    process = subprocess.Popen([sys.executable, '-m', 'buoy_bringup.executables',
                                'buoy_drivers', 'imu_driver', '--ros-args',
                                '-p', f'port:={link}', '-p', 'rate_hz:=100.0'],
                               env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('bench_drivers', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    received = {}
    node.create_subscription(Imu, 'imu/data', lambda m: received.__setitem__(
        sequence_of(m.angular_velocity.x), time.monotonic()), 100)
    try:
        deadline = time.monotonic() + 30.0
        while node.count_publishers('imu/data') == 0 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        if node.count_publishers('imu/data') == 0:
            raise RuntimeError('imu_driver did not come up within 30 s')
        stop_drain.set()
        drain.join()
        device = FakeImu(master)
        writer = threading.Thread(target=device.run, args=(FRAMES,), daemon=True)
        start = time.monotonic()
        writer.start()
        while writer.is_alive() or time.monotonic() - start < FRAMES * PERIOD + 0.3:
            executor.spin_once(timeout_sec=0.01)
        return latencies(device.written, received), len(received)
    finally:
        process.send_signal(subprocess.signal.SIGINT)
        try:
            process.wait(timeout=5.0)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def main() -> int:
    directory = tempfile.mkdtemp(prefix='bench-drivers-')
    master, slave = os.openpty()
    tty.setraw(slave)
    os.set_blocking(master, False)
    link = os.path.join(directory, 'imu')
    os.symlink(os.ttyname(slave), link)
    results = {}
    try:
        results['raw pyserial read'] = run_reader(master, raw_pyserial(link))
        results['transport + parser, no ROS'] = run_reader(master, transport_and_parser(link))
        results['imu_driver -> DDS -> subscriber'] = driver_over_dds(link, master)
    finally:
        os.unlink(link)
        os.close(master)
        os.close(slave)
        os.rmdir(directory)
    print(f'VN-100 $VNYMR at {1 / PERIOD:.0f} Hz, {FRAMES} frames ({WARM_UP} warm-up dropped), '
          'latency from the last byte written to the pty')
    baseline_name = 'raw pyserial read'
    base_values, _ = results[baseline_name]
    base = median_p99(base_values)
    for name in ('transport + parser, no ROS', 'imu_driver -> DDS -> subscriber'):
        values, count = results[name]
        if not values:
            print(f'{name}: nothing received', file=sys.stderr)
            return 1
        figures = median_p99(values)
        for label, value, reference in zip(('median', 'p99'), figures, base):
            report('drivers', f'{name}, {label}', value * 1e3, 'ms', baseline_name,
                   reference * 1e3, LOWER, note=f'{count} of {FRAMES} frames received')
    return 0


if __name__ == '__main__':
    sys.exit(main())
