"""
``./buoy mission``: check a mission file offline, or start, abort, reset the running one.

Usage::

    mission check FILE...        validate, print the plan (exit 1 on a bad file); ``./buoy
                                 mission check`` also rehearses it (buoy_campaign.rehearsal)
    mission start FILE           send it to the mission node (mission/start)
    mission abort [REASON]       safety/abort: emergency ascent, latched (the supervisor
                                 acts even when the mission node is wedged)
    mission reset                safety/reset, then mission/reset
"""
import argparse
import sys

from .mission import load_mission_file, MissionError
from .plan import format_plan, make_plan, Physics

SERVICE_TIMEOUT = 10.0   # s to wait for a service to appear and answer


def parse_args(argv):
    """Parse the command line of ``./buoy mission``."""
    parser = argparse.ArgumentParser(prog='mission', description=__doc__.split('\n')[0])
    commands = parser.add_subparsers(dest='command', required=True)
    check = commands.add_parser('check', help='validate mission files and print their plans')
    check.add_argument('files', nargs='+', metavar='FILE')
    start = commands.add_parser('start', help='start a mission on the running mission node')
    start.add_argument('file', metavar='FILE')
    abort = commands.add_parser('abort', help='abort the running mission (latched)')
    abort.add_argument('reason', nargs='?', default='operator abort')
    commands.add_parser('reset', help='reset the safety supervisor, then the mission node')
    return parser.parse_args(argv)


def check(files):
    """Validate and print each file's plan; returns the exit status (1 if any is bad)."""
    physics = Physics()
    status = 0
    for path in files:
        try:
            mission = load_mission_file(path, physics)
        except MissionError as error:
            print(error, file=sys.stderr)
            status = 1
            continue
        print(format_plan(mission, make_plan(mission, physics)))
    return status


def call(service_type, name, request):
    """Call one service of the running graph; returns (success, message)."""
    from buoy_runtime.dds import apply_network_mode
    import rclpy
    apply_network_mode()   # the stack's DDS network mode (docs/network.md)
    rclpy.init()
    node = rclpy.create_node('mission_cli')
    try:
        client = node.create_client(service_type, name)
        if not client.wait_for_service(timeout_sec=SERVICE_TIMEOUT):
            return False, f'service {name} not available (is the mission graph up?)'
        future = client.call_async(request)
        rclpy.spin_until_future_complete(node, future, timeout_sec=SERVICE_TIMEOUT)
        if not future.done() or future.result() is None:
            # A server that has not yet discovered this new client drops its reply
            # (ros2/ros2#1253): the request may have been served all the same.
            return False, (f'no answer from {name} within {SERVICE_TIMEOUT:g} s: it may have '
                           'been served (see mission/state and safety/status before repeating)')
        return future.result().success, future.result().message
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def main(argv=None):
    """Run ``./buoy mission check|start|abort|reset``."""
    args = parse_args(sys.argv[1:] if argv is None else argv)
    if args.command == 'check':
        raise SystemExit(check(args.files))
    from buoy_msgs.srv import AbortMission, StartMission
    from std_srvs.srv import Trigger
    if args.command == 'start':
        try:
            with open(args.file, encoding='utf-8') as stream:
                text = stream.read()
        except OSError as error:
            raise SystemExit(f'mission: cannot read {args.file}: {error.strerror}')
        results = [call(StartMission, 'mission/start', StartMission.Request(mission_yaml=text))]
    elif args.command == 'abort':
        results = [call(AbortMission, 'safety/abort', AbortMission.Request(reason=args.reason))]
    else:
        results = [call(Trigger, 'safety/reset', Trigger.Request())]
        if results[0][0]:
            results.append(call(Trigger, 'mission/reset', Trigger.Request()))
    for success, message in results:
        print(message, file=sys.stdout if success else sys.stderr)
    raise SystemExit(0 if all(success for success, _ in results) else 1)
