"""
What a campaign leaves: the results table, the outcome tables, trajectories and plots (no ROS).

- ``results.csv`` (and ``results.parquet``): one row per run, tidy: run, seed, one column per
  factor, outcome, cause, error, then the campaign's measures;
- ``outcomes.txt``: outcome counts per level of each factor (continuous factors in
  ``BINS`` equal bins), the causes, and the mean measures per level; printed at the end;
- ``trajectories/run-NNNNN.nc``: on request, one NetCDF file per run (CF attributes);
- ``plots/``: depth envelopes per mission, histograms of the measures, outcome by factor.
"""
import math
import os

from buoy_control.phases import Phase
import numpy as np
import pandas as pd

BINS = 4
TEXT_COLUMNS = ('mission', 'fault.kind', 'fault.phase', 'outcome', 'cause',
                'first_failing_check')
OUTCOMES = ('complete', 'aborted', 'lost', 'error')
OUTCOME_COLOURS = {'complete': 'tab:green', 'aborted': 'tab:orange', 'lost': 'tab:red',
                   'error': 'tab:gray'}
# Trajectory variable -> (NetCDF name, units, long name, standard name or '').
TRAJECTORY_VARIABLES = {
    'x': ('x', 'm', 'horizontal position along the initial heading', ''),
    'depth': ('depth', 'm', 'depth of the pressure port below the free surface', 'depth'),
    'pitch': ('pitch', 'rad', 'pitch angle, nose down positive', 'platform_pitch'),
    'wing': ('wing_angle', 'rad', 'wing angle alpha_w', ''),
    'ballast': ('ballast_volume', 'm3', 'ballast volume relative to neutral trim, + heavy', ''),
    'phase': ('phase', '1', 'mission phase (buoy_msgs/MissionState PHASE_*)', ''),
    'power': ('power', 'W', 'electrical power drawn', ''),
}


def results_frame(campaign, outcomes):
    """Return the tidy results table: one row per run, in run order."""
    factor_columns = [f.key for f in campaign.factors]
    rows = []
    for outcome in outcomes:
        row = outcome.row
        record = {'run': row['run'], 'seed': row['seed']}
        record.update({key: row.get(key) for key in factor_columns})
        record.update(outcome=row['outcome'], cause=row.get('cause') or '')
        for name in campaign.measures:
            value = row.get(name)
            if name in TEXT_COLUMNS:
                record[name] = value or ''
            else:
                record[name] = math.nan if value is None else float(value)
        rows.append(record)
    return pd.DataFrame(rows)


def write_results(frame, directory):
    """Write results.csv, and results.parquet where pyarrow is installed; returns the paths."""
    paths = [os.path.join(directory, 'results.csv')]
    frame.to_csv(paths[0], index=False, float_format='%.9g')
    try:
        import pyarrow  # noqa: F401 - only to know whether Parquet can be written
    except ImportError:
        return paths
    paths.append(os.path.join(directory, 'results.parquet'))
    frame.to_parquet(paths[1], index=False)
    return paths


def read_results(directory):
    """Read results.csv back as it was written: empty text ('' cause) stays '', not NaN."""
    text = {name: str for name in TEXT_COLUMNS}
    frame = pd.read_csv(os.path.join(directory, 'results.csv'), dtype=text)
    present = [name for name in TEXT_COLUMNS if name in frame]
    frame[present] = frame[present].fillna('')
    return frame


def factor_levels(campaign, frame):
    """
    Return {factor key: Series of its level per run}, categorical in the order of the levels.

    Discrete factors with more than one level keep their levels; continuous ones are binned.
    """
    levels = {}
    for factor in campaign.factors:
        column = frame[factor.key]
        if factor.is_discrete:
            if len(factor.values) > 1:      # the levels in the file's order
                names = [os.path.basename(v) if factor.key == 'mission' else str(v)
                         for v in factor.values]
                levels[factor.key] = pd.Series(pd.Categorical(column.astype(str),
                                                              categories=names))
        else:
            binned = pd.cut(column.astype(float), BINS)
            levels[factor.key] = binned.cat.rename_categories(
                lambda interval: f'{interval.left:.4g}..{interval.right:.4g}')
    return levels


def outcome_tables(campaign, frame):
    """
    Return the tables printed at the end, as text.

    Outcome counts per level of each factor (all runs when nothing varies), the count of each
    cause, and the mean of each numeric measure per level.
    """
    present = [o for o in OUTCOMES if (frame['outcome'] == o).any()]
    blocks = []
    levels = factor_levels(campaign, frame) or {'(all runs)': pd.Series(['all'] * len(frame))}
    for key, column in levels.items():
        table = pd.crosstab(column.rename(key), frame['outcome']).reindex(
            columns=present, fill_value=0)
        table['runs'] = table.sum(axis=1)
        blocks.append(table.to_string())
    causes = frame.loc[frame['cause'] != '', 'cause']
    if len(causes):
        counts = causes.value_counts().sort_index()
        blocks.append('causes\n' + counts.to_string())
    numeric = [name for name in campaign.measures if name not in TEXT_COLUMNS]
    if numeric:
        for key, column in factor_levels(campaign, frame).items():
            means = frame[numeric].groupby(column.rename(key), observed=True).mean()
            blocks.append(f'mean measures by {key} (runs where they apply)\n'
                          + means.to_string(float_format=lambda v: f'{v:.4g}'))
    return '\n\n'.join(blocks)


def trajectory_dataset(campaign, run, trajectory, events):
    """One run's trajectory as an xarray Dataset with CF-style attributes."""
    import xarray as xr
    time = np.asarray(trajectory['time'], dtype=float)
    variables = {}
    for key, (name, units, long_name, standard_name) in TRAJECTORY_VARIABLES.items():
        if key not in trajectory:
            continue
        values = np.asarray(trajectory[key])
        attrs = {'units': units, 'long_name': long_name}
        if standard_name:
            attrs['standard_name'] = standard_name
        if key == 'depth':
            attrs['positive'] = 'down'
        if key == 'phase':
            values = values.astype(np.int32)
            attrs['flag_values'] = np.array([int(p) for p in Phase], dtype=np.int32)
            attrs['flag_meanings'] = ' '.join(p.name.lower() for p in Phase)
            del attrs['units']
        variables[name] = ('time', values, attrs)
    dataset = xr.Dataset(variables, coords={'time': ('time', time, {
        'units': 's', 'long_name': 'simulation time since the mission start',
        'standard_name': 'time', 'axis': 'T'})})
    dataset.attrs.update({
        'Conventions': 'CF-1.8', 'featureType': 'trajectory',
        'title': f'campaign {campaign.name}, run {run.index}',
        'source': 'buoy_campaign engine (headless mission, dynamics model)',
        'campaign': campaign.name, 'run': run.index, 'seed': str(run.seed),  # netCDF3: int32
        'factors': '; '.join(f'{k}={v}' for k, v in run.factors.items()),
        'events': '; '.join(f'{t:.2f} {a}->{b} {r}'.strip() for t, a, b, r in events or []),
    })
    return dataset


def write_trajectory(path, campaign, run, trajectory, events):
    """Write one run's trajectory to NetCDF (scipy's netCDF3 writer: no C library needed)."""
    trajectory_dataset(campaign, run, trajectory, events).to_netcdf(path, engine='scipy')


# --- plots -------------------------------------------------------------------------------

def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def plot_envelopes(campaign, frame, outcomes, path, step):
    """Depth envelope per mission: min-max band, 10-90 % band and median over its runs."""
    plt = _pyplot()
    missions = frame['mission'] if 'mission' in frame else pd.Series(
        [os.path.basename(campaign.missions[0])] * len(frame))
    names = list(dict.fromkeys(missions))
    figure, axes = plt.subplots(len(names), 1, figsize=(9, 3.2 * len(names)), squeeze=False)
    for axis, name in zip(axes[:, 0], names):
        series = [o.envelope for o, m in zip(outcomes, missions) if m == name and len(o.envelope)]
        if series:
            length = max(len(s) for s in series)
            grid = np.full((len(series), length), np.nan)
            for row, values in enumerate(series):
                grid[row, :len(values)] = values
            time = np.arange(length) * step
            counts = np.sum(np.isfinite(grid), axis=0)
            with np.errstate(all='ignore'):
                low, high = np.nanmin(grid, axis=0), np.nanmax(grid, axis=0)
                p10, median, p90 = np.nanpercentile(grid, [10, 50, 90], axis=0)
            axis.fill_between(time, low, high, color='tab:blue', alpha=0.15, label='min-max')
            axis.fill_between(time, p10, p90, color='tab:blue', alpha=0.35, label='10-90 %')
            axis.plot(time, median, color='tab:blue', label='median')
            axis.set_xlim(0, time[counts > 0][-1] if (counts > 0).any() else 1)
        axis.invert_yaxis()
        axis.set_title(f'{name}: {len(series)} runs')
        axis.set_ylabel('depth (m)')
        axis.grid(alpha=0.3)
        axis.legend(loc='lower right', fontsize=8)
    axes[-1, 0].set_xlabel('time since the start (s)')
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


def plot_histograms(campaign, frame, path):
    """One histogram per numeric measure (runs where it applies)."""
    plt = _pyplot()
    names = [n for n in campaign.measures if n != 'first_failing_check']
    if not names:
        return False
    columns = min(3, len(names))
    rows = math.ceil(len(names) / columns)
    figure, axes = plt.subplots(rows, columns, figsize=(4 * columns, 3 * rows), squeeze=False)
    for axis, name in zip(axes.flat, names):
        values = frame[name].astype(float)
        values = values[np.isfinite(values)]
        if len(values):
            axis.hist(values, bins=min(20, max(5, len(values) // 2)), color='tab:blue')
        axis.set_title(f'{name} ({len(values)} runs)', fontsize=9)
        axis.grid(alpha=0.3)
    for axis in list(axes.flat)[len(names):]:
        axis.set_visible(False)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return True


def plot_outcomes(campaign, frame, path):
    """Stacked outcome counts per level of each factor."""
    plt = _pyplot()
    levels = factor_levels(campaign, frame)
    if not levels:
        return False
    figure, axes = plt.subplots(len(levels), 1, figsize=(9, 3 * len(levels)), squeeze=False)
    for axis, (key, column) in zip(axes[:, 0], levels.items()):
        table = pd.crosstab(column, frame['outcome'])
        bottom = np.zeros(len(table))
        for outcome in OUTCOMES:
            if outcome in table:
                axis.bar(table.index, table[outcome], bottom=bottom, label=outcome,
                         color=OUTCOME_COLOURS[outcome])
                bottom += table[outcome].to_numpy()
        axis.set_title(key)
        axis.set_ylabel('runs')
        axis.tick_params(axis='x', labelrotation=30, labelsize=8)
        axis.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return True
