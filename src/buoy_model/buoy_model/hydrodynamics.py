"""
Wing hydrodynamic coefficients behind one interface, with two implementations.

A model maps the wing's angle of attack alpha (rad, any value in [-pi, pi]; |alpha| > pi/2
is reversed flow, trailing edge first) to (C_L, C_D, C_M): lift and drag coefficients on
the wing planform area and the pitching moment coefficient about the quarter chord
(positive leading edge up, the aerodynamic convention). The plant samples the model once
onto a fine table (``tabulate``) that its compiled kernel interpolates.
"""
import csv
import math
from pathlib import Path

import numpy as np

from . import kernel

QUARTER_CHORD = 0.25
# Regularisation of C_M / C_N when converting a moment to a centre of pressure.
NORMAL_FORCE_FLOOR = 0.05


def helmbold_lift_slope(aspect_ratio):
    """Finite-wing lift slope (1/rad), Helmbold's formula."""
    return 2.0 * math.pi * aspect_ratio / (2.0 + math.sqrt(aspect_ratio ** 2 + 4.0))


def viterna_normal_force(aspect_ratio):
    """Flat-plate normal-force coefficient at 90 degrees (Viterna & Corrigan)."""
    return 1.11 + 0.018 * aspect_ratio


def _acute(alpha):
    """Angle between the flow and the chord line in [-pi/2, pi/2] and a reversed-flow mask."""
    alpha = np.asarray(alpha, dtype=float)
    reversed_flow = np.abs(alpha) > math.pi / 2
    acute = np.where(alpha > math.pi / 2, alpha - math.pi,
                     np.where(alpha < -math.pi / 2, alpha + math.pi, alpha))
    return acute, reversed_flow


class QuasiSteadyWing:
    """Thin flat-plate wing: attached lifting line blended into flat-plate separated flow."""

    def __init__(self, aspect_ratio, zero_lift_drag=0.025, oswald_efficiency=0.8,
                 stall_angle=math.radians(8.0), stall_width=math.radians(2.0),
                 normal_force_90=None):
        self.aspect_ratio = aspect_ratio
        self.lift_slope = helmbold_lift_slope(aspect_ratio)
        self.zero_lift_drag = zero_lift_drag
        self.oswald_efficiency = oswald_efficiency
        self.stall_angle = stall_angle
        self.stall_width = stall_width
        self.normal_force_90 = (viterna_normal_force(aspect_ratio)
                                if normal_force_90 is None else normal_force_90)

    @classmethod
    def from_parameters(cls, params):
        """Build the wing from PlantParameters (aspect ratio, ``hydrodynamics.*`` keys)."""
        return cls(params.aspect_ratio,
                   zero_lift_drag=params['hydrodynamics.zero_lift_drag'],
                   oswald_efficiency=params['hydrodynamics.oswald_efficiency'],
                   stall_angle=params['hydrodynamics.stall_angle'],
                   stall_width=params['hydrodynamics.stall_width'],
                   normal_force_90=params['hydrodynamics.normal_force_90'])

    def separation(self, acute_magnitude):
        """Weight of the separated solution, 0 (attached) .. 1 (fully stalled)."""
        return 1.0 / (1.0 + np.exp(-(acute_magnitude - self.stall_angle) / self.stall_width))

    def centre_of_pressure(self, alpha):
        """Centre of pressure, fraction of chord from the geometric leading edge."""
        acute, reversed_flow = _acute(alpha)
        magnitude = np.abs(acute)
        forward = QUARTER_CHORD + 0.25 * self.separation(magnitude) * np.sin(magnitude)
        return np.where(reversed_flow, 1.0 - forward, forward)

    def coefficients(self, alpha):
        """Return (C_L, C_D, C_M) at angles of attack ``alpha`` (rad, arrays allowed)."""
        acute, _ = _acute(alpha)
        magnitude = np.abs(acute)
        sigma = self.separation(magnitude)
        a = self.lift_slope
        cl_attached = a * magnitude
        cd_attached = self.zero_lift_drag + cl_attached ** 2 / (
            math.pi * self.oswald_efficiency * self.aspect_ratio)
        sin_a = np.sin(magnitude)
        cos_a = np.cos(magnitude)
        cl_separated = self.normal_force_90 * sin_a * cos_a
        cd_separated = self.zero_lift_drag * cos_a ** 2 + self.normal_force_90 * sin_a ** 2
        cl = np.sign(acute) * ((1.0 - sigma) * cl_attached + sigma * cl_separated)
        cd = (1.0 - sigma) * cd_attached + sigma * cd_separated
        alpha = np.asarray(alpha, dtype=float)
        normal = cl * np.cos(alpha) + cd * np.sin(alpha)
        cm = (QUARTER_CHORD - self.centre_of_pressure(alpha)) * normal
        return cl, cd, cm


class CoefficientTableError(ValueError):
    """A coefficient CSV is missing, malformed or does not cover the needed angles."""


class TableWing:
    """
    Coefficients interpolated from a CSV table ``alpha_deg,CL,CD,CM``.

    Accepted coverage: 0..90 deg or more (mirrored to negative angles with C_L and C_M odd,
    C_D even; beyond the last row up to 180 deg a front-back symmetric plate is assumed),
    or the full -180..180 deg (used as given).
    """

    COLUMNS = ('alpha_deg', 'cl', 'cd', 'cm')

    def __init__(self, alpha_deg, cl, cd, cm, source='table'):
        self.source = source
        alpha_deg, cl, cd, cm = (np.asarray(v, dtype=float) for v in (alpha_deg, cl, cd, cm))
        self._alpha, self._cl, self._cd, self._cm = self._cover(alpha_deg, cl, cd, cm)

    @classmethod
    def from_csv(cls, path):
        """Read a table ``alpha_deg,CL,CD,CM`` (``#`` comments); CoefficientTableError if bad."""
        path = Path(path)
        if not path.is_file():
            raise CoefficientTableError(f'{path}: coefficient table not found')
        rows = []
        with open(path, newline='', encoding='utf-8') as stream:
            reader = csv.reader(line for line in stream if not line.lstrip().startswith('#'))
            header = next(reader, None)
            if header is None:
                raise CoefficientTableError(f'{path}: empty file, expected a header '
                                            f'alpha_deg,CL,CD,CM')
            names = tuple(h.strip().lower() for h in header)
            if names != cls.COLUMNS:
                raise CoefficientTableError(f'{path}: header must be alpha_deg,CL,CD,CM, '
                                            f'got {",".join(header)}')
            for line_number, row in enumerate(reader, start=2):
                if not row or all(not cell.strip() for cell in row):
                    continue
                if len(row) != 4:
                    raise CoefficientTableError(
                        f'{path}:{line_number}: expected 4 columns, got {len(row)}')
                try:
                    values = [float(cell) for cell in row]
                except ValueError as error:
                    raise CoefficientTableError(
                        f'{path}:{line_number}: not a number ({error})') from error
                if not all(math.isfinite(v) for v in values):
                    raise CoefficientTableError(f'{path}:{line_number}: non-finite value')
                rows.append(values)
        if len(rows) < 2:
            raise CoefficientTableError(f'{path}: needs at least two data rows')
        data = np.array(rows)
        try:
            return cls(data[:, 0], data[:, 1], data[:, 2], data[:, 3], source=str(path))
        except CoefficientTableError as error:
            raise CoefficientTableError(f'{path}: {error}') from None

    @staticmethod
    def _cover(alpha_deg, cl, cd, cm):
        if np.any(np.diff(alpha_deg) <= 0.0):
            raise CoefficientTableError('alpha_deg must increase strictly')
        if alpha_deg[0] < -180.0 or alpha_deg[-1] > 180.0:
            raise CoefficientTableError('alpha_deg must lie within [-180, 180]')
        if np.any(cd < 0.0):
            raise CoefficientTableError(
                f'CD must not be negative (row with alpha_deg = {alpha_deg[np.argmax(cd < 0)]:g})')
        if alpha_deg[0] <= -180.0 + 1e-9 and alpha_deg[-1] >= 180.0 - 1e-9:
            return np.radians(alpha_deg), cl, cd, cm
        if abs(alpha_deg[0]) > 1e-9 or alpha_deg[-1] < 90.0:
            raise CoefficientTableError(
                f'alpha_deg covers [{alpha_deg[0]:g}, {alpha_deg[-1]:g}]; it must cover either '
                f'0..90 (or more) or the full -180..180')
        alpha = np.radians(alpha_deg)
        if alpha_deg[-1] < 180.0:
            # Reversed flow by front-back symmetry: the coefficients at pi - a mirror those
            # at a, with the centre of pressure reflected about mid-chord.
            mirror = alpha[alpha < math.pi - alpha[-1] - 1e-12][::-1]
            extra = math.pi - mirror
            cl_m = np.interp(mirror, alpha, cl)
            cd_m = np.interp(mirror, alpha, cd)
            cm_m = np.interp(mirror, alpha, cm)
            cn_m = cl_m * np.cos(mirror) + cd_m * np.sin(mirror)
            xcp = QUARTER_CHORD - cm_m * cn_m / (cn_m ** 2 + NORMAL_FORCE_FLOOR ** 2)
            cl_extra = -cl_m
            cn_extra = cl_extra * np.cos(extra) + cd_m * np.sin(extra)
            cm_extra = (QUARTER_CHORD - (1.0 - xcp)) * cn_extra
            alpha = np.concatenate([alpha, extra])
            cl = np.concatenate([cl, cl_extra])
            cd = np.concatenate([cd, cd_m])
            cm = np.concatenate([cm, cm_extra])
        positive = alpha > 0.0
        return (np.concatenate([-alpha[positive][::-1], alpha]),
                np.concatenate([-cl[positive][::-1], cl]),
                np.concatenate([cd[positive][::-1], cd]),
                np.concatenate([-cm[positive][::-1], cm]))

    def coefficients(self, alpha):
        """Return (C_L, C_D, C_M) at angles of attack ``alpha`` (rad), interpolated linearly."""
        alpha = np.asarray(alpha, dtype=float)
        return (np.interp(alpha, self._alpha, self._cl),
                np.interp(alpha, self._alpha, self._cd),
                np.interp(alpha, self._alpha, self._cm))


def wing_model(params):
    """Return the wing model the parameters select (built-in or the CSV table)."""
    if params['hydrodynamics.model'] == 'table':
        return TableWing.from_csv(params.table_path())
    return QuasiSteadyWing.from_parameters(params)


def table_grid():
    """Angles (rad) at which the kernel's coefficient table is sampled."""
    return kernel.TABLE_ALPHA_MIN + kernel.TABLE_STEP * np.arange(kernel.TABLE_SIZE)


def tabulate(model, lift_factor=1.0, drag_factor=1.0):
    """
    Sample a model onto the kernel's table: rows C_L, C_D, centre of pressure.

    ``lift_factor`` and ``drag_factor`` scale C_L and C_D where the centre of pressure stays
    (a perturbation, or a trial's identified ``hydrodynamics.lift_factor``/``wing_drag_factor``).
    """
    alpha = table_grid()
    cl, cd, cm = model.coefficients(alpha)
    normal = cl * np.cos(alpha) + cd * np.sin(alpha)
    centre = QUARTER_CHORD - cm * normal / (normal ** 2 + NORMAL_FORCE_FLOOR ** 2)
    return np.ascontiguousarray(np.vstack([cl * lift_factor, cd * drag_factor,
                                           np.clip(centre, 0.0, 1.0)]))
