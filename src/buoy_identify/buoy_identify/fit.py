"""
Least-squares identification of the dynamics model's parameters from a trial (no rclpy).

The model is the plant's own: :func:`buoy_model.kernel.rk4_inputs`, the plant's RK4 step,
driven by the measured wing angle and ballast volume. The record is cut into segments away
from the surface and the bottom (at most ``SEGMENT`` s each), each started from its measured
depth, pitch and sink rate (and X rate with a track; without one a glide's forward speed is
guessed from the steady glide). These start values are fitted with the unknowns (nuisance
parameters, each of its own segment only), so that the noise of a measured start neither
biases the unknowns nor is left out of their intervals. ``scipy.optimize.least_squares``
(trust region reflective, bounds, exact trust-region steps on the Jacobian of finite
differences grouped by its sparsity) fits the simulated port depth, pitch and, with a track, X
to the measured ones. Intervals and the identifiability check: see :class:`Identification`.
"""
from dataclasses import dataclass, replace
import math
import time

from buoy_model import Dynamics, kernel, load_parameters
import numpy as np
from scipy import stats
from scipy.optimize import least_squares

DT = 0.05               # s, integration step (the plant node's default step)
SEGMENT = 60.0          # s, longest segment simulated from one measured start
MIN_SEGMENT = 15.0      # s, shorter stretches away from surface and bottom are not used
SURFACE_CLEARANCE = 0.6  # m, of port depth: the hull is fully wet below it
BOTTOM_CLEARANCE = 0.5  # m, above the bottom: no contact
SAMPLE_PERIOD = 0.1     # s, between compared samples (the depth sensor's rate)
START_WINDOW = 1.0      # s, of measurements a segment's start state is fitted over
ARGO_WING = math.radians(70.0)   # |alpha_w| above this: Argo, no forward speed at the start
CONFIDENCE = 0.95
IDENTIFIED_SPREAD = 0.5  # a 95 % half-width above this fraction of the scale: not identified
CORRELATED = 0.95       # |correlation| above which two parameters cannot be told apart
START_NAMES = ('sink', 'forward', 'z', 'theta')  # m/s, m/s, m, rad (pitch rate: measured)
FORWARD = 1
START_SCALE = (0.05, 0.05, 0.01, 0.01)   # typical sizes of the start values' errors
START_RANGE = (1.0, 1.0, 0.5, 0.5)      # how far the fit may move them from the guess
WING_RESOLUTION = 2 * math.pi / 4096   # rad: the servo reports whole ticks (Dynamixel)
BALLAST_RESOLUTION = 0.1e-6            # m^3: the pump's volume sensor steps by 0.1 mL
NOMINAL_SIGMA = {'depth': 0.01, 'pitch': 0.01, 'x': 0.05}   # m, rad, m: first-pass weights


@dataclass(frozen=True)
class Unknown:
    """A parameter identification may estimate: its parameter-file key and how it is shown."""

    name: str
    key: str            # key of the parameters file it is written to
    unit: str           # unit as shown
    shown: float        # factor from SI to the shown unit
    scale: float        # typical size (SI), for the scaled Jacobian and the spread test
    low: float          # bounds (SI)
    high: float


UNKNOWNS = (
    Unknown('trim (neutral ballast volume)', 'vehicle.hull_volume', 'mL', 1e6, 10e-6,
            -300e-6, 300e-6),
    Unknown('Argo vertical drag factor', 'hydrodynamics.sphere_drag_factor', '', 1.0, 1.3,
            0.1, 5.0),
    Unknown('sphere added-mass coefficient', 'vehicle.sphere_added_mass_coefficient', '', 1.0,
            0.5, 0.0, 2.0),
    Unknown('wing lift factor', 'hydrodynamics.lift_factor', '', 1.0, 1.0, 0.1, 5.0),
    Unknown('wing drag factor', 'hydrodynamics.wing_drag_factor', '', 1.0, 1.0, 0.1, 5.0),
)


class IdentificationError(ValueError):
    """A record that cannot be identified from (too short, always at the surface, ...)."""


class PlantModel:
    """The plant's dynamics with the :data:`UNKNOWNS` replaced, packed for the kernel."""

    def __init__(self, params=None):
        self.params = params if params is not None else load_parameters()
        self.dynamics = Dynamics(self.params)
        p = self.params
        self.rho = p.reference_density
        self.sphere_volume = p.sphere_volume
        table = self.dynamics.table
        self._lift = table[0] / p['hydrodynamics.lift_factor']
        self._drag = table[1] / p['hydrodynamics.wing_drag_factor']
        self.port = (p['sensors.pressure_port_x'], p['sensors.pressure_port_z'])
        self.water_depth = p['environment.water_depth']
        self.paper = np.array([
            (p.buoyant_mass - p['vehicle.mass']) / self.rho,
            p['hydrodynamics.sphere_drag_factor'], p['vehicle.sphere_added_mass_coefficient'],
            p['hydrodynamics.lift_factor'], p['hydrodynamics.wing_drag_factor']])

    def packed(self, values):
        """Return (packed vector, table) for the unknowns' ``values`` (SI, UNKNOWNS order)."""
        trim, drag, added, lift, wing_drag = values
        p = self.dynamics.packed.copy()
        p[kernel.BUOYANT_MASS] = p[kernel.MASS] + self.rho * trim
        p[kernel.SPHERE_DRAG_FACTOR] = drag
        p[kernel.SPHERE_ADDED_MASS] = added * self.rho * self.sphere_volume
        params = self.params
        p[kernel.BOTTOM_DAMPING] = (2.0 * params['environment.bottom_damping_ratio'] * math.sqrt(
            params['environment.bottom_stiffness'] * (p[kernel.MASS]
                                                      + p[kernel.SPHERE_ADDED_MASS])))
        table = self.dynamics.table.copy()
        table[0] = self._lift * lift
        table[1] = self._drag * wing_drag
        return p, table

    def port_depth(self, history):
        """Depth (m) of the pressure port along a state history (N, 6)."""
        theta = history[:, 2]
        return np.maximum(0.0, history[:, 1] + self.port[0] * np.sin(theta)
                          + self.port[1] * np.cos(theta))

    def parameter_values(self, values):
        """``{key: value}`` of the parameters file for the unknowns' ``values`` (SI)."""
        trim, drag, added, lift, wing_drag = values
        return {'vehicle.hull_volume': self.params['vehicle.mass'] / self.rho + trim,
                'hydrodynamics.sphere_drag_factor': drag,
                'vehicle.sphere_added_mass_coefficient': added,
                'hydrodynamics.lift_factor': lift,
                'hydrodynamics.wing_drag_factor': wing_drag}


@dataclass
class Segment:
    """A stretch of the record simulated from one measured start."""

    grid: np.ndarray        # s, integration times
    wing: np.ndarray        # rad, measured alpha_w on the grid
    ballast: np.ndarray     # m^3, measured ballast on the grid
    times: np.ndarray       # s, compared sample times
    depth: np.ndarray       # m, measured port depth at ``times``
    pitch: np.ndarray       # rad
    x: np.ndarray           # m, track X relative to the start (None without a track)
    start: tuple            # measured at the start: START_NAMES (forward 0 without a track)
    glide: bool             # the wing is out of its Argo position at the start
    pitch_rate: float       # rad/s, measured at the start


def _local_line(signal, begin, width):
    """(value at begin, slope) of a straight line through a signal's samples in [begin, +width]."""
    chosen = (signal.time >= begin) & (signal.time <= begin + width)
    if np.count_nonzero(chosen) < 3:
        return float(signal.at(begin)), 0.0
    slope, offset = np.polyfit(signal.time[chosen] - begin, signal.value[chosen], 1)
    return float(offset), float(slope)


def hydrostatic_depth(record, model):
    """
    Return the record with its port depth from its measured pressure, by the model's water.

    The depth driver converts with its own density and gravity (9.80665 m/s^2 against the
    model's 9.81 is a 0.035 % scale on every depth, 0.07 % on the drag factor); the model's
    atmosphere, gravity and density profile make the depth the plant's own. A record without a
    usable pressure (absent, not finite or not above a tenth of the atmosphere) is kept as is.
    """
    pressure = record.pressure
    params = model.params
    atmosphere = params['environment.atmospheric_pressure']
    if pressure is None or not (np.all(np.isfinite(pressure.value))
                                and np.all(pressure.value > 0.1 * atmosphere)):
        return record
    depths = np.linspace(0.0, 2.0 * model.water_depth + 10.0, 4001)
    gauge = np.array([kernel.gauge_pressure(d, model.dynamics.profile,
                                            params['environment.gravity']) for d in depths])
    depth = np.interp(pressure.value - atmosphere, gauge, depths, left=0.0)
    return replace(record, depth=type(pressure)(pressure.time, depth))


def make_segments(record, model):
    """Cut the record into Segments away from the surface and the bottom (see module doc)."""
    first, last = record.span
    if last - first < MIN_SEGMENT:
        raise IdentificationError(f'the record spans {last - first:.1f} s: at least '
                                  f'{MIN_SEGMENT:g} s are needed')
    grid = np.arange(first, last, DT)
    depth = record.depth.at(grid)
    valid = (depth > SURFACE_CLEARANCE) & (depth < model.water_depth - BOTTOM_CLEARANCE)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], valid.astype(int), [0]])))
    segments = []
    for begin, end in zip(edges[::2], edges[1::2]):
        length = (end - begin) * DT
        if length < MIN_SEGMENT:
            continue
        pieces = math.ceil(length / SEGMENT)
        bounds = np.linspace(begin, end, pieces + 1).astype(int)
        segments += [_segment(record, model, grid[a:b]) for a, b in zip(bounds, bounds[1:])]
    if not segments:
        raise IdentificationError(
            f'no stretch of {MIN_SEGMENT:g} s or more between {SURFACE_CLEARANCE:g} m below the '
            f'surface and {BOTTOM_CLEARANCE:g} m above the bottom: nothing to identify from')
    return segments


def _segment(record, model, grid):
    t0 = grid[0]
    port_depth, sink = _local_line(record.depth, t0, START_WINDOW)
    theta, _ = _local_line(record.pitch, t0, START_WINDOW / 2)
    q = float(record.pitch_rate.at(t0))
    px, pz = model.port
    z = port_depth - px * math.sin(theta) - pz * math.cos(theta)
    z_rate = sink - (px * math.cos(theta) - pz * math.sin(theta)) * q
    times = np.arange(t0, grid[-1] + 1e-9, SAMPLE_PERIOD)
    track = record.x
    glide = abs(float(record.wing_angle.at(t0))) <= ARGO_WING
    x, forward = None, 0.0
    if track is not None:
        x0, forward = _local_line(track, t0, START_WINDOW)
        x = track.at(times) - x0
    return Segment(grid - t0, record.wing_angle.at(grid), record.ballast_volume.at(grid),
                   times, record.depth.at(times), record.pitch.at(times), x,
                   (z_rate, forward, z, theta), glide, q)


def _initial_state(start, q):
    sink, forward, z, theta = start
    c, s = math.cos(theta), math.sin(theta)
    return np.array([0.0, z, theta, forward * c + sink * s, -forward * s + sink * c, q])


def simulate(model, segment, values, start=None):
    """
    State history (len(grid), 6) of a segment for the unknowns' ``values`` (SI).

    ``start``: the START_NAMES values at the start; None: as measured.
    """
    p, table = model.packed(values)
    start = segment.start if start is None else start
    return kernel.rk4_inputs(_initial_state(start, segment.pitch_rate), DT,
                             segment.wing, segment.ballast, p, table, model.dynamics.profile)


def _predictions(model, segment, history):
    """Return the simulated (port depth, pitch, X) at the segment's compared sample times."""
    t = segment.grid + segment.times[0]
    return (np.interp(segment.times, t, model.port_depth(history)),
            np.interp(segment.times, t, history[:, 2]),
            np.interp(segment.times, t, history[:, 0]))


@dataclass
class Identification:
    """
    What :func:`identify` found.

    ``estimate`` and ``half_width`` (SI) are None for a parameter not identified; ``reasons``
    says why for those. The 95 % interval is estimate +- half_width, with half_width = t x the
    standard error from the covariance s^2 (J^T J)^-1 at the solution (J the Jacobian of the
    weighted residuals, s^2 their variance), inflated by the residuals' autocorrelation
    (``inflation``: the samples carry the information of N / inflation independent ones), the
    nuisance start values included. ``singular_values`` are those of the Jacobian of every
    unknown (columns scaled by each unknown's scale) at the solution, ``sensitivity`` each
    column's norm over the largest.
    """

    unknowns: tuple
    paper: np.ndarray
    estimate: list
    half_width: list
    reasons: dict
    singular_values: list
    sensitivity: dict
    correlation: dict              # (name, name) -> correlation of two identified unknowns
    rms: dict                      # signal -> (before, after) RMS residual
    inflation: float
    segments: list
    seconds: float
    evaluations: int               # simulations of the whole record
    values: np.ndarray             # SI, every unknown (paper value where not identified)
    starts: list                   # per segment the START_NAMES values, fitted
    guesses: list                  # per segment the START_NAMES values, before fitting
    degrees: list = None           # per unknown the t quantile's degrees of freedom, or None

    def changed_parameters(self, model):
        """``{key: value}`` of the identified unknowns, for a parameters file."""
        values = model.parameter_values(self.values)
        return {u.key: values[u.key] for u, e in zip(self.unknowns, self.estimate)
                if e is not None}


class _Problem:
    """Residuals of the free unknowns plus each segment's start values (nuisances)."""

    def __init__(self, model, segments, free, fixed_values, sigma, guesses):
        self.model, self.segments, self.free = model, segments, list(free)
        self.fixed = np.array(fixed_values, dtype=float)
        self.sigma = sigma
        self.guesses = guesses
        self.nuisance = []          # (segment index, index in START_NAMES)
        for i, segment in enumerate(segments):
            self.nuisance += [(i, k) for k in range(len(START_NAMES))
                              if k != FORWARD or (segment.glide and segment.x is None)]
        self.evaluations = 0
        self._last = (None, None)     # the last residuals (the Jacobian starts from them)

    def start(self):
        """Return the first vector: the free unknowns' fixed values, the guessed starts."""
        return np.concatenate([self.fixed[self.free],
                               [self.guesses[i][k] for i, k in self.nuisance]])

    def split(self, vector):
        """(values of every unknown, per segment [sink, forward]) of a parameter vector."""
        values = self.fixed.copy()
        values[self.free] = vector[:len(self.free)]
        starts = [list(g) for g in self.guesses]
        for (i, k), value in zip(self.nuisance, vector[len(self.free):]):
            starts[i][k] = value
        return values, starts

    def residual_parts(self, vector):
        """{signal: [residuals of each segment]} (m, rad, m) of a parameter vector."""
        self.evaluations += 1
        values, starts = self.split(vector)
        parts = {'depth': [], 'pitch': [], 'x': []}
        for segment, start in zip(self.segments, starts):
            history = simulate(self.model, segment, values, start)
            depth, pitch, x = _predictions(self.model, segment, history)
            parts['depth'].append(depth - segment.depth)
            parts['pitch'].append(pitch - segment.pitch)
            if segment.x is not None:
                parts['x'].append(x - segment.x)
        return parts

    def residuals(self, vector):
        """Return the weighted residuals, segment by segment (the order of :meth:`_rows`)."""
        parts = self.residual_parts(vector)
        blocks = []
        for i, segment in enumerate(self.segments):
            blocks += [parts['depth'][i] / self.sigma['depth'],
                       parts['pitch'][i] / self.sigma['pitch']]
            if segment.x is not None:
                blocks.append(parts['x'][i] / self.sigma['x'])
        result = np.concatenate(blocks)
        self._last = (np.array(vector), result)
        return result

    def jacobian(self, vector):
        """
        Forward-difference Jacobian of :meth:`residuals` (dense; steps of 1e-4 of the scales).

        A segment's start values change its own residuals only, so one evaluation perturbs
        one start value (e.g. the sink speed) of every segment at once: the Jacobian costs
        len(free) + len(START_NAMES) simulations of the record.
        """
        residuals = self._last[1] if np.array_equal(self._last[0], vector) else (
            self.residuals(vector))
        steps = 1e-4 * self.scales()
        low, high = self.bounds()
        steps = np.where(vector + steps > high, -steps, steps)
        n_free = len(self.free)
        columns = np.empty((len(residuals), len(vector)))
        groups = [[k] for k in range(n_free)] + [
            [n_free + c for c, (_, kind) in enumerate(self.nuisance) if kind == which]
            for which in range(len(START_NAMES))]
        rows = self._rows()
        for group in groups:
            if not group:
                continue
            moved = vector.copy()
            moved[group] += steps[group]
            change = (self.residuals(moved) - residuals)
            if len(group) == 1 and group[0] < n_free:
                columns[:, group[0]] = change / steps[group[0]]
                continue
            for k in group:
                segment = self.nuisance[k - n_free][0]
                columns[:, k] = 0.0
                columns[rows[segment], k] = change[rows[segment]] / steps[k]
        return columns

    def _rows(self):
        """Return the slice of the residual vector that belongs to each segment."""
        slices, begin = [], 0
        for segment in self.segments:
            count = len(segment.times) * (3 if segment.x is not None else 2)
            slices.append(slice(begin, begin + count))
            begin += count
        return slices

    def bounds(self):
        """Lower and upper bounds of the parameter vector (START_RANGE about the guesses)."""
        low = [UNKNOWNS[j].low for j in self.free] + [
            self.guesses[i][k] - START_RANGE[k] for i, k in self.nuisance]
        high = [UNKNOWNS[j].high for j in self.free] + [
            self.guesses[i][k] + START_RANGE[k] for i, k in self.nuisance]
        return np.array(low), np.array(high)

    def scales(self):
        """Typical sizes of the parameters (the solver's ``x_scale``)."""
        return np.array([UNKNOWNS[j].scale for j in self.free]
                        + [START_SCALE[k] for _, k in self.nuisance])

    def solve(self, start):
        """``least_squares`` from ``start`` (trust region reflective, grouped differences)."""
        low, high = self.bounds()
        start = np.clip(start, low + 1e-12, high - 1e-12)
        return least_squares(self.residuals, start, jac=self.jacobian, bounds=(low, high),
                             x_scale=self.scales(), method='trf', tr_solver='exact',
                             xtol=1e-6, ftol=1e-6, max_nfev=100)


def _autocorrelation_inflation(parts, sigma, lags=300):
    """
    1 + 2 sum of the residuals' autocorrelation up to its first non-positive lag.

    The factor by which correlated residuals overstate the information of independent
    ones (the effective number of samples is N over it); the largest over the signals,
    from each signal's segments pooled.
    """
    worst = 1.0
    for name, series in parts.items():
        if not series:
            continue
        lags_here = min(lags, min(len(s) for s in series) - 1)
        sums = np.zeros(lags_here + 1)
        for values in series:
            values = (values - values.mean()) / sigma[name]
            spectrum = np.fft.rfft(values, 2 * len(values))
            sums += np.fft.irfft(spectrum * np.conj(spectrum))[:lags_here + 1]
        if sums[0] <= 0.0:
            continue
        rho = sums / sums[0]
        stop = np.flatnonzero(rho[1:] <= 0.0)
        end = stop[0] + 1 if stop.size else len(rho)
        worst = max(worst, 1.0 + 2.0 * float(np.sum(rho[1:end])))
    return worst


def _inverse_information(jacobian, scales, floor=1e-9):
    """
    (J^T J)^-1 through the SVD of the scaled Jacobian J diag(scales).

    A direction whose singular value is below ``floor`` of the largest gets that floor: its
    parameters come out with huge variances (not identified) instead of the zero variance a
    pseudo-inverse would give them.
    """
    _, singular, rows = np.linalg.svd(jacobian * scales, full_matrices=False)
    singular = np.maximum(singular, floor * singular[0])
    scaled = (rows.T / singular ** 2) @ rows
    return scaled * np.outer(scales, scales)


def _resolution_shift(problem, vector, jacobian, bread):
    """
    Return how far the inputs' resolution can move each parameter (SI, a bound, not noise).

    The wing angle is known to half a tick (WING_RESOLUTION), in the worst case the same way
    on both signs of alpha_w (a scale error, which lift would absorb); the ballast volume to
    half a BALLAST_RESOLUTION step (an offset, which the trim would absorb). Each is flown once
    and its residuals' change mapped through the least-squares solution, -(J^T J)^-1 J^T dr;
    the two moves are added.
    """
    base = problem.residuals(vector)
    total = np.zeros(len(vector))
    for field_name, change in (('wing', lambda s: s.wing + WING_RESOLUTION / 2 * np.sign(s.wing)),
                               ('ballast', lambda s: s.ballast + BALLAST_RESOLUTION / 2)):
        moved = [replace(s, **{field_name: change(s)}) for s in problem.segments]
        shifted = _Problem(problem.model, moved, problem.free, problem.fixed, problem.sigma,
                           problem.guesses)
        total += np.abs(bread @ (jacobian.T @ (shifted.residuals(vector) - base)))
    return total


def _segment_robust_covariance(bread, jacobian, residuals, rows):
    """
    Return the segment-clustered (sandwich) covariance of the parameters.

    bread (sum_s J_s^T r_s r_s^T J_s) bread x G / (G - 1) over the G segments: whatever
    correlates the residuals within a segment (a start or a model error that persists, not
    only the sensors' noise) counts, as long as the segments are independent of each other.
    """
    meat = np.zeros_like(bread)
    for block in rows:
        score = jacobian[block].T @ residuals[block]
        meat += np.outer(score, score)
    count = len(rows)
    return bread @ meat @ bread * (count / max(1, count - 1))


def _effective_segments(bread, jacobian, rows, count):
    """
    Return the degrees of freedom of each of the first ``count`` parameters' clustered variance.

    Imbens and Kolesar's (2016) Satterthwaite approximation: parameter k's clustered variance
    is sum_s (a_s^T r_s)^2 with a_s = J_s bread e_k; for independent residuals of one variance
    it is distributed as sum_i lambda_i chi^2_1 over the eigenvalues of C = W^T W, W = M A
    (A the weights a_s on their segment's rows, one column a segment; M = I - J bread J^T,
    the fit's residual maker), and its degrees of freedom are (tr C)^2 / tr(C^2). Where a
    parameter is told only by a few segments (the wing factors by the glides), or only by the
    contrast between two kinds of segments that trade it off against another (wing drag
    against Argo drag, correlated by the edge-on wing's C_D0), they are far fewer than the
    G - 1 of the segments, and its t quantile is larger.
    """
    degrees = np.empty(count)
    for k in range(count):
        weights = jacobian @ bread[:, k]
        spread = np.zeros((len(weights), len(rows)))
        for column, block in enumerate(rows):
            spread[block, column] = weights[block]
        residual = spread - jacobian @ (bread @ (jacobian.T @ spread))
        gram = residual.T @ residual
        degrees[k] = np.trace(gram) ** 2 / max(float(np.sum(gram * gram)), 1e-300)
    return degrees


def _guessed_starts(model, segments):
    """
    Each segment's start (START_NAMES): a first guess for the fit.

    As measured; the forward speed of a glide without a track from the paper model's steady
    glide at the start's inputs (0 in Argo mode).
    """
    guesses = []
    for segment in segments:
        start = list(segment.start)
        if segment.glide and segment.x is None:
            m0 = (segment.ballast[0] - model.paper[0]) * model.rho
            try:
                forward = model.dynamics.steady_glide(segment.wing[0], m0).forward
            except (ValueError, RuntimeError):
                forward = 0.0
            start[FORWARD] = float(np.clip(forward, -0.9, 0.9))
        guesses.append(tuple(start))
    return guesses


def _fit(model, segments, free, paper, guesses):
    """Two passes (nominal weights, then each signal's RMS residual); the last problem."""
    problem = _Problem(model, segments, free, paper, NOMINAL_SIGMA, guesses)
    result = problem.solve(problem.start())
    evaluations = problem.evaluations
    parts = problem.residual_parts(result.x)
    sigma = {name: (max(float(np.sqrt(np.mean(np.concatenate(series) ** 2))), 1e-6)
                    if series else NOMINAL_SIGMA[name]) for name, series in parts.items()}
    weighted = _Problem(model, segments, free, paper, sigma, guesses)
    result = weighted.solve(result.x)
    weighted.evaluations += evaluations
    return weighted, result


def identify(record, params=None, unknowns=UNKNOWNS):
    """
    Identify ``unknowns`` (default all of :data:`UNKNOWNS`) from ``record`` on ``params``.

    An unknown whose interval is wider than IDENTIFIED_SPREAD of its scale, or that cannot be
    told apart from another (|correlation| > CORRELATED), is fixed at its paper value with the
    reason, and the rest is fitted again. Returns an :class:`Identification`.
    """
    began = time.perf_counter()
    model = PlantModel(params)
    segments = make_segments(hydrostatic_depth(record, model), model)
    order = [UNKNOWNS.index(u) for u in unknowns]
    free = list(order)
    paper = model.paper
    guesses = _guessed_starts(model, segments)
    before = _Problem(model, segments, [], paper, NOMINAL_SIGMA, guesses).residual_parts(
        np.zeros(0))
    reasons = {UNKNOWNS[j].name: 'not asked for' for j in range(len(UNKNOWNS))
               if j not in order}
    evaluations = 0
    while True:
        problem, result = _fit(model, segments, free, paper, guesses)
        evaluations += problem.evaluations
        jacobian = result.jac.toarray() if hasattr(result.jac, 'toarray') else result.jac
        dof = max(1, len(result.fun) - len(result.x))
        parts = problem.residual_parts(result.x)
        inflation = _autocorrelation_inflation(parts, problem.sigma)
        bread = _inverse_information(jacobian, problem.scales())
        covariance = bread * 2.0 * result.cost / dof * inflation
        robust = _segment_robust_covariance(bread, jacobian, result.fun, problem._rows())
        n_free = len(free)
        scales = np.array([UNKNOWNS[j].scale for j in free])
        deviation = np.sqrt(np.clip(np.diag(covariance)[:n_free], 1e-300, None))
        correlation = covariance[:n_free, :n_free] / np.outer(deviation, deviation)
        degrees = _effective_segments(bread, jacobian, problem._rows(), n_free)
        quantile = stats.t.ppf(0.5 + CONFIDENCE / 2, np.maximum(1.0, degrees))
        resolution = _resolution_shift(problem, result.x, jacobian, bread)[:n_free]
        spread = (quantile * np.sqrt(np.maximum(np.diag(covariance), np.diag(robust))[:n_free])
                  + resolution)
        norms = np.linalg.norm(jacobian[:, :n_free] * scales, axis=0)
        low, high = problem.bounds()
        at_bound = [j for k, j in enumerate(free)
                    if min(result.x[k] - low[k], high[k] - result.x[k]) < 1e-6 * scales[k]]
        worst, why = _least_identified(free, spread / scales, correlation, norms, at_bound)
        if worst is None:
            break
        reasons[UNKNOWNS[free[worst]].name] = why
        free.pop(worst)
        if not free:
            break
    values, starts = problem.split(result.x)
    scaled = _scaled_jacobian(problem, values, starts, order)
    column = np.linalg.norm(scaled, axis=0)
    estimate = [float(values[j]) if j in free else None for j in range(len(UNKNOWNS))]
    half_width = [float(spread[free.index(j)]) if j in free else None
                  for j in range(len(UNKNOWNS))]
    degrees = [float(degrees[free.index(j)]) if j in free else None
               for j in range(len(UNKNOWNS))]
    rms = {name: (float(np.sqrt(np.mean(np.concatenate(before[name]) ** 2))),
                  float(np.sqrt(np.mean(np.concatenate(parts[name]) ** 2))))
           for name in parts if parts[name]}
    pairs = {(UNKNOWNS[a].name, UNKNOWNS[b].name): float(correlation[i, k])
             for i, a in enumerate(free) for k, b in enumerate(free) if i < k}
    return Identification(
        unknowns=UNKNOWNS, paper=paper, estimate=estimate, half_width=half_width,
        reasons=reasons, singular_values=[float(v) for v in np.linalg.svd(
            scaled, compute_uv=False)],
        sensitivity={UNKNOWNS[j].name: float(c / column.max()) for j, c in zip(order, column)},
        correlation=pairs, rms=rms, inflation=inflation, segments=segments,
        seconds=time.perf_counter() - began, evaluations=evaluations, values=values,
        starts=starts, guesses=guesses, degrees=degrees)


def _least_identified(free, relative_spread, correlation, norms, at_bound):
    """(index in ``free``, reason) of the unknown to fix next, or (None, '') when all are fine."""
    worst = int(np.argmax(relative_spread))
    if relative_spread[worst] <= IDENTIFIED_SPREAD:
        if not at_bound:
            return None, ''
        worst = free.index(at_bound[0])
        unknown = UNKNOWNS[at_bound[0]]
        return worst, (f'the fit ran to its bound ({unknown.low * unknown.shown:g}..'
                       f'{unknown.high * unknown.shown:g} {unknown.unit}'.rstrip()
                       + '): the record does not fix it within its physical range')
    peers = [(abs(correlation[worst, k]), k) for k in range(len(free)) if k != worst]
    strongest = max(peers) if peers else (0.0, None)
    share = norms[worst] / norms.max() if norms.max() > 0 else 0.0
    if share < 1e-3:
        why = (f'the fitted signals do not depend on it (sensitivity {share:.1e} of the most '
               "sensitive unknown's): the record never exercises it")
    elif strongest[0] > CORRELATED:
        why = (f'its effect cannot be told apart from that of '
               f'{UNKNOWNS[free[strongest[1]]].name} (correlation {strongest[0]:.3f})')
    else:
        why = (f'its 95 % interval (+-{relative_spread[worst] * 100:.0f} % of its scale) is '
               f'wider than {IDENTIFIED_SPREAD * 100:.0f} %: the record holds too little of '
               f"what it changes (sensitivity {share:.2f} of the most sensitive unknown's)")
    return worst, why


def _scaled_jacobian(problem, values, starts, order, step=1e-3):
    """
    Central-difference Jacobian of the weighted residuals in every unknown of ``order``.

    Each column is multiplied by the unknown's scale; the start values stay at ``starts``.
    """
    fitted = _Problem(problem.model, problem.segments, order, values, problem.sigma, starts)
    base = fitted.start()
    columns = []
    for k, j in enumerate(order):
        h = step * UNKNOWNS[j].scale
        plus, minus = base.copy(), base.copy()
        plus[k] += h
        minus[k] -= h
        columns.append((fitted.residuals(plus) - fitted.residuals(minus)) / (2 * h)
                       * UNKNOWNS[j].scale)
    return np.array(columns).T


def predictions(identification, model, fitted=True):
    """Per segment (times, simulated port depth, pitch, X): fitted, or paper and guessed."""
    values = identification.values if fitted else model.paper
    starts = identification.starts if fitted else identification.guesses
    out = []
    for segment, start in zip(identification.segments, starts):
        history = simulate(model, segment, values, start)
        out.append((segment.times, *_predictions(model, segment, history)))
    return out
