"""
Chaos runs: one node of the sim graph SIGKILLed at a seeded moment of a mission (no ROS).

A run is made from its seed alone (:func:`plan_run`): the node, drawn from
:data:`CHAOS_NODES`, and the moment, drawn uniformly from :data:`KILL_WINDOW` of the
mission plan's duration (s of simulation time after the mission's start). The ROS side
(:mod:`buoy_bringup.chaos_runner`) flies it and fills a :class:`ChaosRun`; :func:`judge_run`
passes a run only if the mission completed with nothing latched, or the supervisor latched
and the buoy surfaced, and the bag is intact: readable, with mission events, and the
completion or the abort's cause in it.

The nodes are those of the graph that respawn and whose death the stack must ride out: the
five drivers, the safety supervisor and the mission node. The plant is the simulation
itself (required: its death stops the graph). The recorder is left out: a respawned
recorder refuses to write into the bag directory it left (a bag is never overwritten), so
the rest of the run goes unrecorded by design and no bag of that run can be intact; its
crash is covered by ``./buoy recover`` and the recorder's own tests.
"""
from dataclasses import dataclass, field
import random

CHAOS_NODES = ('ballast_driver', 'depth_driver', 'hull_driver', 'imu_driver', 'mission',
               'safety', 'wing_driver')
KILL_WINDOW = (0.05, 0.8)   # fractions of the plan's duration the kill moment is drawn from
COMPLETE = 'complete'
LATCHED = 'latched'


@dataclass(frozen=True)
class ChaosPlan:
    """What a seed decides: the node to SIGKILL and when (s after the mission's start)."""

    seed: int
    node: str
    at: float


def plan_run(seed, duration, nodes=CHAOS_NODES, window=KILL_WINDOW):
    """Return the ChaosPlan of ``seed`` for a mission of ``duration`` s (the same every time)."""
    if not nodes:
        raise ValueError('no node to kill')
    if not duration > 0:
        raise ValueError(f'mission duration must be positive, got {duration}')
    rng = random.Random(seed)
    node = rng.choice(sorted(nodes))
    return ChaosPlan(seed, node, round(rng.uniform(window[0], window[1]) * float(duration), 1))


@dataclass
class ChaosRun:
    """
    What was seen of one run; times in s of simulation time (None: never).

    ``killed``: the kill was made (the mission was still running at its moment), with the
    mission's ``phase`` and the buoy's ``depth`` then; ``outcome``: COMPLETE, LATCHED or ''
    (neither within the run's limit); ``cause``: the latched cause; ``surface_after``: latch
    to the buoy at the surface; ``bag_*``: what the bag holds (``bag_error``: why it could
    not be read).
    """

    plan: ChaosPlan
    killed: bool = False
    phase: str = ''
    depth: float = None
    outcome: str = ''
    cause: str = ''
    surface_after: float = None
    bag_error: str = 'not read'
    bag_mission_events: int = 0
    bag_aborts: list = field(default_factory=list)
    bag_completed: bool = False
    wall_time: float = None
    notes: list = field(default_factory=list)


def judge_run(run):
    """Return the failures of a ChaosRun: [] when it passed."""
    failures = []
    if not run.killed:
        failures.append(f'the mission ended before the kill at {run.plan.at:g} s')
    if run.outcome == LATCHED and run.surface_after is None:
        failures.append(f'latched {run.cause} but never surfaced')
    elif run.outcome not in (COMPLETE, LATCHED):
        failures.append('the mission neither completed nor latched')
    if run.bag_error:
        failures.append(f'bag: {run.bag_error}')
        return failures
    if not run.bag_mission_events:
        failures.append('bag: no mission events')
    if run.outcome == COMPLETE and not run.bag_completed:
        failures.append('bag: no mission complete event')
    if run.outcome == LATCHED and run.cause not in run.bag_aborts:
        failures.append(f'bag: no abort with cause {run.cause} '
                        f'(aborts: {", ".join(run.bag_aborts) or "none"})')
    return failures


def counts(runs):
    """Count ChaosRuns: {'runs', 'complete', 'latched_surfaced', 'failed'}."""
    verdicts = [(run, not judge_run(run)) for run in runs]
    return {'runs': len(runs),
            'complete': sum(ok and run.outcome == COMPLETE for run, ok in verdicts),
            'latched_surfaced': sum(ok and run.outcome == LATCHED for run, ok in verdicts),
            'failed': sum(not ok for _, ok in verdicts)}


def format_table(runs):
    """Return the table of ChaosRuns (one line each), their failures, then the counts."""
    def number(value, digits=1):
        return '-' if value is None else f'{value:.{digits}f}'

    header = ('seed', 'killed', 'at s', 'phase', 'depth m', 'outcome', 'surface s', 'bag',
              'wall s', 'result')
    lines = [[str(r.plan.seed), r.plan.node, f'{r.plan.at:g}', r.phase or '-',
              number(r.depth, 2),
              (r.outcome + (f' {r.cause}' if r.cause else '')) or '-', number(r.surface_after),
              'ok' if not r.bag_error else 'NO', number(r.wall_time, 0),
              'FAIL' if judge_run(r) else 'PASS'] for r in runs]
    widths = [max(len(c) for c in column) for column in zip(header, *lines)]
    text = ['  '.join(f'{c:<{w}}' for c, w in zip(line, widths)).rstrip()
            for line in [header] + lines]
    text.insert(1, '  '.join('-' * w for w in widths))
    for run in runs:
        text += [f'seed {run.plan.seed}: {failure}' for failure in judge_run(run)]
        text += [f'seed {run.plan.seed}: note: {note}' for note in run.notes]
    total = counts(runs)
    text.append(f"{total['runs']} runs: {total['complete']} complete, "
                f"{total['latched_surfaced']} latched and surfaced, {total['failed']} failed")
    return '\n'.join(text)
