"""
The recorder's disk: free space of a bag's filesystem and the deletion of old runs (no rclpy).

Runs are laid out as ``./buoy demo`` and the vehicle's service make them:
``RUNS/<date>-<time>/bag`` (``20261222-130501``). Retention deletes the oldest of the run
directories beside the current one, never the current one, never a symbolic link
(``runs/latest``) and nothing whose name is not a run's; a bag that is not in a run directory
of that name has no runs beside it.
"""
import os
from pathlib import Path
import re
import shutil

RUN_NAME = re.compile(r'^\d{8}-\d{6}$')   # <date>-<time>, as ./buoy demo names a run


def free_bytes(path):
    """Return the bytes an unprivileged writer may still use on the filesystem of ``path``."""
    stats = os.statvfs(path)
    return stats.f_bavail * stats.f_frsize


def run_directory(bag_directory):
    """Return the run directory the bag is in (``RUNS/<date>-<time>``), or None."""
    run = Path(bag_directory).resolve().parent
    return run if RUN_NAME.match(run.name) else None


def older_runs(bag_directory):
    """Return the run directories beside the bag's run directory, oldest first."""
    run = run_directory(bag_directory)
    if run is None:
        return []
    return sorted((entry for entry in run.parent.iterdir()
                   if RUN_NAME.match(entry.name) and entry.is_dir() and not entry.is_symlink()
                   and entry.resolve() != run), key=lambda entry: entry.name)


def delete_oldest_runs(bag_directory, min_free):
    """
    Delete the oldest runs beside the bag's until ``min_free`` bytes are free.

    Returns the deleted directories; stops when none is left (the current run is kept).
    """
    deleted = []
    for run in older_runs(bag_directory):
        if free_bytes(bag_directory) >= min_free:
            break
        shutil.rmtree(run)
        deleted.append(run)
    return deleted
