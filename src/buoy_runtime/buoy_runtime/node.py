"""
The main() of every buoy node: start, spin until SIGINT or SIGTERM, stop cleanly.

rclpy's own signal handlers shut the context down from inside the handler, which races
with a spinning executor (an RCLError and exit status 1 instead of a clean stop, seen on a
loaded machine) and can interrupt a callback half way (a bag record half written). Here a
signal only sets a flag that the loop checks between callbacks, so a stop is always clean,
even one that arrives while the node is still starting. A node that wants to know at once
(a driver's I/O thread, so that a device vanishing during shutdown is not an alarm) defines
``on_stop_requested()``: the signal handler calls it, so it must only set a flag.

Exit status: 0 after a stop, :data:`BAD_PARAMETER_STATUS` (2) when the node cannot start
because of a parameter (the message names it), :data:`START_FAILURE_STATUS` (1) for the
other start-up errors a node declares (e.g. a bag that already exists).

Every node spins on the executor that ``BUOY_EXECUTOR`` names (:func:`make_executor`):
``events`` (the default), rclpy's C++ EventsExecutor, which dispatches each message or
timer from its own event at a tenth of the Python executor's CPU; ``single``, rclpy's
SingleThreadedExecutor, the fallback. A bad value exits with :data:`BAD_PARAMETER_STATUS`.

Before rclpy starts, the DDS network mode of ``BUOY_DDS`` is applied (buoy_runtime.dds):
every node listens on loopback and shared memory only unless ``BUOY_DDS=multihost``,
however it was started (``./buoy up``, ``ros2 launch``, ``ros2 run``). A bad value exits
with :data:`BAD_PARAMETER_STATUS`.
"""
import os
import signal
import sys
import threading

from buoy_runtime.dds import apply_network_mode
import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.signals import SignalHandlerOptions

SPIN_PERIOD = 0.1            # s, the longest a stop request waits for the spin loop
BAD_PARAMETER_STATUS = 2
START_FAILURE_STATUS = 1
EXECUTOR_VARIABLE = 'BUOY_EXECUTOR'
EXECUTORS = {'events': EventsExecutor, 'single': SingleThreadedExecutor}
DEFAULT_EXECUTOR = 'events'


def executor_kind() -> str:
    """Return the executor ``BUOY_EXECUTOR`` names (default ``events``); ValueError if unknown."""
    kind = os.environ.get(EXECUTOR_VARIABLE, '') or DEFAULT_EXECUTOR
    if kind not in EXECUTORS:
        known = ', '.join(sorted(EXECUTORS))
        raise ValueError(f'{EXECUTOR_VARIABLE}={kind!r} is not one of {known}')
    return kind


def make_executor():
    """Return a new executor of the kind ``BUOY_EXECUTOR`` names (see the module docstring)."""
    return EXECUTORS[executor_kind()]()


class StopRequest:
    """Whether SIGINT or SIGTERM arrived; what a node's own loop polls (see ``work``)."""

    def __init__(self):
        self._event = threading.Event()
        self.node = None

    def __bool__(self) -> bool:
        return self._event.is_set()

    def wait(self, timeout: float) -> bool:
        """Sleep up to ``timeout`` s or until the stop request; return whether it came."""
        return self._event.wait(timeout)

    def request(self, *_signal) -> None:
        """Ask the node to stop (the signal handler); tell the node if it wants to know."""
        self._event.set()
        hook = getattr(self.node, 'on_stop_requested', None)
        if hook is not None:
            hook()


def spin(node, stop: StopRequest) -> int:
    """Spin ``node`` until ``stop``; the default ``work`` of :func:`run_node`."""
    executor = make_executor()
    executor.add_node(node)
    try:
        while not stop and rclpy.ok():
            executor.spin_once(timeout_sec=SPIN_PERIOD)
    finally:
        executor.shutdown()
    return 0


def run_node(make_node, name: str, args=None, work=spin, start_errors=()) -> int:
    """
    Create the node, run ``work(node, stop)``, destroy the node; return the exit status.

    ``make_node()`` builds the node (after rclpy.init with ``args``); ``work`` returns the
    exit status (default: :func:`spin` until SIGINT/SIGTERM). A ParameterException or
    ValueError raised by ``make_node`` exits with status 2, an exception of
    ``start_errors`` with status 1, each with a message on stderr.
    """
    try:
        apply_network_mode()
        executor_kind()
    except ValueError as error:
        print(f'{name}: {error}', file=sys.stderr, flush=True)
        return BAD_PARAMETER_STATUS
    stop = StopRequest()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    for stop_signal in (signal.SIGINT, signal.SIGTERM):
        signal.signal(stop_signal, stop.request)
    node = None
    try:
        try:
            node = make_node()
        except (ParameterException, ValueError) as error:
            print(f'{name}: bad parameter: {error}', file=sys.stderr, flush=True)
            return BAD_PARAMETER_STATUS
        except tuple(start_errors) as error:
            print(f'{name}: {error}', file=sys.stderr, flush=True)
            return START_FAILURE_STATUS
        stop.node = node
        if stop:          # the signal came while the node was starting
            stop.request()
        return work(node, stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


def main(make_node, name: str = None, args=None, **options) -> None:
    """Run the node as an executable's whole main: :func:`run_node`, then exit with its status."""
    raise SystemExit(run_node(make_node, name or getattr(make_node, '__name__', 'node'),
                              args, **options))
