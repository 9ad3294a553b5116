"""
Flying a campaign's runs: in this process, on a pool of local processes, or on a Dask cluster.

Each run is flown by :func:`fly_run`, which never raises: a run whose engine raises comes back
as a row with outcome ``error`` and the exception, so one bad run does not stop a campaign.
Results are put back in run order, so the table is the same for any number of workers and
any order of completion (each run's values depend only on the campaign file and its index).
"""
from concurrent.futures import as_completed, ProcessPoolExecutor
from dataclasses import dataclass, replace
import hashlib
import os
import tempfile
import traceback

import numpy as np

from . import engine

ENVELOPE_STEP = 2.0     # s between the depth samples every run keeps for the envelope plots


@dataclass
class RunOutcome:
    """What one run gave: its table row, its depth on the envelope grid, and (if asked) more."""

    index: int
    row: dict
    envelope: np.ndarray            # depth every ENVELOPE_STEP s from the start
    trajectory: dict = None         # the engine's arrays, when trajectories are kept
    events: list = None
    error: str = None               # the traceback of a run that raised


def _fly_text(spec, text):
    """
    Fly ``spec`` with its mission given as YAML ``text`` (a mission with factors applied).

    The engine reads a mission file: the text goes into a temporary file named by its hash
    (so the engine's per-process cache of missions and plans still serves it), removed after.
    """
    digest = hashlib.sha256(text.encode('utf-8')).hexdigest()[:16]
    name = os.path.basename(spec.mission).rsplit('.', 1)[0]
    path = os.path.join(tempfile.gettempdir(),
                        f'buoy-campaign-{os.getpid()}-{name}-{digest}.yaml')
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(text)
    try:
        return engine.fly(replace(spec, mission=path))
    finally:
        os.unlink(path)


def fly_run(run, keep_trajectory=False):
    """Fly one campaign Run; returns its RunOutcome, with outcome 'error' if the engine raised."""
    row = {'run': run.index, 'seed': run.seed, **run.factors}
    try:
        if run.mission_text is None:
            result = engine.fly(run.spec)
        else:
            result = _fly_text(run.spec, run.mission_text)
    except Exception as error:  # noqa: B902 - any failure of a run is reported, not raised
        row.update(outcome='error', cause=f'{type(error).__name__}: {error}')
        return RunOutcome(run.index, row, np.zeros(0), error=traceback.format_exc())
    row.update(outcome=result.outcome, cause=result.cause or '')
    row.update(result.measures)
    trajectory = result.trajectory or {}
    envelope = np.zeros(0)
    if len(trajectory.get('time', ())):
        grid = np.arange(0.0, trajectory['time'][-1] + ENVELOPE_STEP / 2, ENVELOPE_STEP)
        envelope = np.interp(grid, trajectory['time'], trajectory['depth'])
    return RunOutcome(run.index, row, envelope,
                      trajectory if keep_trajectory else None,
                      list(result.events) if keep_trajectory else None)


def _serial(runs, keep, report):
    for run in runs:
        report(fly_run(run, keep))


def _pool(runs, keep, report, workers):
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(fly_run, run, keep) for run in runs]
        for future in as_completed(futures):
            report(future.result())


def _dask(runs, keep, report, client):
    from distributed import as_completed as dask_completed
    futures = client.map(fly_run, runs, keep_trajectory=keep, pure=False)
    for future in dask_completed(futures):
        report(future.result())
        future.release()


def fly_runs(runs, workers=None, client=None, keep_trajectories=False, on_result=None):
    """
    Fly ``runs``; returns their RunOutcomes in run order.

    ``client``: a ``distributed.Client`` (the runs go to its cluster); else ``workers``
    processes of this machine (default: one per core; 1: in this process).
    ``on_result(outcome)`` is called as each run finishes, in the order they finish.
    """
    outcomes = {}

    def report(outcome):
        outcomes[outcome.index] = outcome
        if on_result is not None:
            on_result(outcome)

    runs = list(runs)
    if client is not None:
        _dask(runs, keep_trajectories, report, client)
    else:
        workers = workers or os.cpu_count() or 1
        if workers == 1 or len(runs) == 1:
            _serial(runs, keep_trajectories, report)
        else:
            _pool(runs, keep_trajectories, report, min(workers, len(runs)))
    return [outcomes[run.index] for run in runs]
