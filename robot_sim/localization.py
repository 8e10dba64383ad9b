"""The robot's localization components as pure models: amcl and mrpt from laser scans, aruco from markers.

Each is a real estimator, a particle filter over (x, y, theta) in the map frame, so that a scan that
stops arriving, a dark corridor or a cloud that spreads out shows up as the lost estimate a real
localization node would report. The ROS nodes wrap these classes; nothing here knows about ROS.

All three share one odometry motion model (``sample_motion_model_odometry`` of Thrun, Burgard and Fox,
*Probabilistic Robotics*, table 5.6, with the noise as amcl computes it), effective-sample-size
triggered low-variance resampling, and the same "lost" rule:

- the position spread (square root of the largest eigenvalue of the particles' x/y covariance)
  exceeds ``lost_std_m``, or
- no usable observation (a scan with enough returns, or a detection of a known marker) has arrived
  for more than ``timeout_s`` seconds, measured on the stamps of odometry, observations and the
  optional ``now_s`` given to ``estimate``.

"lost" describes the current estimate and is not latched: when observations resume and the cloud
contracts, the estimate is no longer lost.

Like amcl, a filter only corrects after the robot has moved ``update_min_d_m`` or turned
``update_min_a_rad`` since the last correction (and once after every ``reset``). Correcting again
and again on the same view while standing still would make the cloud over-confident; it also makes
the motion noise independent of how often odometry arrives, because odometry is accumulated and
sampled in steps of about that size. A skipped observation still counts as usable for the timeout.

Determinism: every random draw comes from the ``numpy.random.Generator`` given to the constructor (or
one made from the integer seed given instead), so the same seed and the same inputs give bit-identical
estimates.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np
import numpy.typing as npt
from scipy import ndimage  # no scipy stubs in the venv

from robot_sim.frames import compose, relative, wrap_angle, wrap_angles
from robot_sim.observations import FloatArray, LaserScan, MarkerObservation, Pose
from world_description.model import Marker, Wall, WorldMap

IntArray = npt.NDArray[np.intp]

_AT_CENTRE = Pose(0.0, 0.0, 0.0)


def _as_rng(rng: np.random.Generator | int) -> np.random.Generator:
    return rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)


# --------------------------------------------------------------------------------------------------
# Likelihood field
# --------------------------------------------------------------------------------------------------


class LikelihoodField:
    """Distance from any point to the nearest wall, precomputed on a grid (the map amcl and mrpt use).

    The walls are rasterised into an occupancy grid of ``resolution_m`` cells covering the walls'
    bounding box plus ``margin_m``; scipy's exact Euclidean distance transform then gives, per cell,
    the distance from its centre to the nearest occupied cell's centre (accurate to about one cell).
    Points outside the grid get ``max_distance_m``, the largest distance in the grid (infinity for a
    map without walls).

    Memory: one float32 per cell, i.e. 4 bytes × (width / resolution) × (height / resolution); the
    CP3 map (101 m × 82 m of walls, 1 m margin, 0.05 m cells) is 2069 × 1685 cells, about 14 MB,
    built in about 0.25 s (0.5 s on a cold first call); the default building, 1401 × 841 cells, 4.7 MB,
    in 0.05 s. Build it once per map (``likelihood_field_for`` caches it) and share it between
    localizers: the distance grid is read-only.
    """

    def __init__(self, walls: Sequence[Wall], resolution_m: float = 0.05, margin_m: float = 1.0) -> None:
        if resolution_m <= 0.0 or margin_m < 0.0:
            raise ValueError(f"resolution_m must be > 0 and margin_m >= 0, got {resolution_m}, {margin_m}")
        self.resolution_m = float(resolution_m)
        if not walls:
            self.origin_x = self.origin_y = 0.0
            self.max_distance_m = math.inf
            grid = np.full((1, 1), np.inf, dtype=np.float32)
        else:
            ends = np.array([[w.start.x, w.start.y, w.end.x, w.end.y] for w in walls], dtype=np.float64)
            xs, ys = ends[:, [0, 2]], ends[:, [1, 3]]
            self.origin_x = float(xs.min()) - margin_m
            self.origin_y = float(ys.min()) - margin_m
            width = math.ceil((float(xs.max()) + margin_m - self.origin_x) / resolution_m) + 1
            height = math.ceil((float(ys.max()) + margin_m - self.origin_y) / resolution_m) + 1
            free = np.ones((height, width), dtype=bool)  # [row = y, column = x]
            # Sample every wall at half a cell so that no cell it crosses is skipped.
            lengths = np.hypot(ends[:, 2] - ends[:, 0], ends[:, 3] - ends[:, 1])
            counts = np.ceil(lengths / (0.5 * resolution_m)).astype(np.intp) + 1
            wall_of = np.repeat(np.arange(len(walls)), counts)
            starts = np.cumsum(counts) - counts
            t = (np.arange(int(counts.sum())) - starts[wall_of]) / np.maximum(counts[wall_of] - 1, 1)
            px = ends[wall_of, 0] + t * (ends[wall_of, 2] - ends[wall_of, 0])
            py = ends[wall_of, 1] + t * (ends[wall_of, 3] - ends[wall_of, 1])
            cols, rows = self._cells(px, py)
            free[rows, cols] = False
            grid = ndimage.distance_transform_edt(free).astype(np.float32)
            grid *= np.float32(resolution_m)
            self.max_distance_m = float(grid.max())
        grid.flags.writeable = False
        self._grid = grid
        self.height, self.width = grid.shape

    @property
    def nbytes(self) -> int:
        """Memory held by the distance grid."""
        return int(self._grid.nbytes)

    def _cells(self, xs: FloatArray, ys: FloatArray) -> tuple[IntArray, IntArray]:
        cols = np.floor((xs - self.origin_x) / self.resolution_m).astype(np.intp)
        rows = np.floor((ys - self.origin_y) / self.resolution_m).astype(np.intp)
        return cols, rows

    def distance(self, xs: npt.ArrayLike, ys: npt.ArrayLike) -> FloatArray:
        """Distance (m) from each point to the nearest wall; ``max_distance_m`` outside the grid."""
        x = np.asarray(xs, dtype=np.float64)
        y = np.asarray(ys, dtype=np.float64)
        cols, rows = self._cells(x, y)
        inside = (cols >= 0) & (cols < self.width) & (rows >= 0) & (rows < self.height)
        result = np.full(np.broadcast(x, y).shape, self.max_distance_m, dtype=np.float64)
        result[inside] = self._grid[rows[inside], cols[inside]]
        return result


@lru_cache(maxsize=8)
def _cached_field(walls: tuple[Wall, ...], resolution_m: float, margin_m: float) -> LikelihoodField:
    return LikelihoodField(walls, resolution_m, margin_m)


def likelihood_field_for(world: WorldMap, resolution_m: float = 0.05, margin_m: float = 1.0) -> LikelihoodField:
    """The map's likelihood field, built once per (walls, resolution, margin) and then shared."""
    return _cached_field(tuple(world.walls), float(resolution_m), float(margin_m))


# --------------------------------------------------------------------------------------------------
# Parameters and the estimate
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True, kw_only=True)
class FilterParams:
    """What every particle filter here needs: size, motion noise, correction gating, the lost rule.

    ``alphas`` are amcl's odom_alpha1..4: rotation noise from rotation, rotation noise from
    translation, translation noise from translation, translation noise from rotation (the standard
    deviation of a step's noise is sqrt(alpha_a * delta_a² + alpha_b * delta_b²)).
    """

    particles: int = 300
    alphas: tuple[float, float, float, float] = (0.1, 0.1, 0.1, 0.1)
    update_min_d_m: float = 0.2
    update_min_a_rad: float = math.pi / 6.0
    resample_ess_ratio: float = 0.5  # resample when N_eff < ratio × particles
    lost_std_m: float = 1.0
    timeout_s: float = 2.0

    def __post_init__(self) -> None:
        if self.particles < 1:
            raise ValueError(f"particles must be >= 1, got {self.particles}")
        if any(a < 0.0 for a in self.alphas):
            raise ValueError(f"alphas must be >= 0, got {self.alphas}")
        if not 0.0 < self.resample_ess_ratio <= 1.0:
            raise ValueError(f"resample_ess_ratio must be in (0, 1], got {self.resample_ess_ratio}")
        if self.update_min_d_m < 0.0 or self.update_min_a_rad < 0.0:
            raise ValueError("update_min_d_m and update_min_a_rad must be >= 0")
        if self.lost_std_m <= 0.0 or self.timeout_s <= 0.0:
            raise ValueError("lost_std_m and timeout_s must be > 0")


@dataclass(frozen=True, kw_only=True)
class ScanLocalizerParams(FilterParams):
    """The likelihood field range-finder model (Probabilistic Robotics table 6.3) and its options.

    Each used beam's endpoint is looked up in the likelihood field; its distance d to the nearest
    wall, clipped at ``max_distance_m``, gives p = z_hit · exp(-d² / 2 sigma_hit²) + z_rand / range_max.
    ``likelihood="product"`` multiplies the beams' p (the textbook model, as mrpt's
    ``lmLikelihoodField_Thrun``); ``"sum_of_cubes"`` uses 1 + Σ p³ (what amcl's likelihood_field model
    computes: a much flatter weight that tolerates unmodelled obstacles but converges more slowly).
    Beams at or beyond range_max, below range_min or not finite are skipped; a scan with fewer than
    ``min_valid_beams`` usable beams is not usable (a failed sensor or an empty view).
    """

    max_beams: int = 30
    sigma_hit_m: float = 0.2
    z_hit: float = 0.95
    z_rand: float = 0.05
    max_distance_m: float = 2.0
    likelihood: Literal["product", "sum_of_cubes"] = "product"
    min_valid_beams: int = 5

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.max_beams < 1 or self.min_valid_beams < 1:
            raise ValueError("max_beams and min_valid_beams must be >= 1")
        if self.sigma_hit_m <= 0.0 or self.max_distance_m <= 0.0:
            raise ValueError("sigma_hit_m and max_distance_m must be > 0")
        if self.z_hit < 0.0 or self.z_rand < 0.0 or self.z_hit + self.z_rand <= 0.0:
            raise ValueError("z_hit and z_rand must be >= 0 and not both 0")


AMCL_PARAMS = ScanLocalizerParams(
    particles=300,
    alphas=(0.1, 0.1, 0.1, 0.1),
    update_min_d_m=0.2,
    update_min_a_rad=math.pi / 6.0,
    resample_ess_ratio=0.5,
    max_beams=30,
    sigma_hit_m=0.2,
    z_hit=0.95,
    z_rand=0.05,
    max_distance_m=2.0,
    likelihood="sum_of_cubes",
    timeout_s=8.0,
)
"""amcl (its ROS 1 defaults, which CP3 ran, where known): laser_max_beams 30, laser_sigma_hit 0.2,
z_hit/z_rand 0.95/0.05, laser_likelihood_max_dist 2.0, update_min_d 0.2 m, update_min_a π/6, and amcl's
sum-of-cubes beam combination. The flat sum-of-cubes weight is why amcl tolerates returns from things
the map lacks (the kinect sees low boxes; with a plain product and a 2 m clip such a filter diverges),
and why it converges slowly (about 15 s of driving from a 0.5 m offset) and tracks to about 0.1 m.
Motion noise 0.1 rather than amcl's 0.2: amcl's default "diff" model used the variance expression as a
standard deviation, and amcl's documentation advises much smaller alphas with the corrected model used
here. 300 fixed particles stand in for amcl's KLD-adaptive 100–5000, which settle at a few hundred
once tracking. Timeout 8 s (as for mrpt and aruco): long enough to cross a large room whose walls are
beyond the scanner's reach on odometry alone, short enough to notice a dead sensor."""

MRPT_PARAMS = ScanLocalizerParams(
    particles=400,
    alphas=(0.1, 0.1, 0.1, 0.1),
    update_min_d_m=0.1,
    update_min_a_rad=0.1,
    resample_ess_ratio=0.5,
    max_beams=36,
    sigma_hit_m=0.2,
    z_hit=0.95,
    z_rand=0.05,
    max_distance_m=0.3,
    likelihood="product",
    timeout_s=8.0,
)
"""mrpt_localization (pf-localization): the textbook product of beam likelihoods
(lmLikelihoodField_Thrun) with LF_stdHit 0.2 (as mrpt_localization configurations set it; MRPT's own
default is 0.35), LF_zHit/LF_zRandom 0.95/0.05 and LF_maxCorrsDistance 0.3 m, so one unexplained beam
costs at most a factor of about 3 (that clip is what keeps the product robust to unmapped obstacles);
LF_decimation 5, i.e. 36 of 181 beams; more particles and more frequent corrections (every 0.1 m /
0.1 rad). It converges within a few seconds, tracks to about 5 cm and costs more CPU than amcl, as CP3
measured (NUC utilisation at start 0.6 for mrpt against 0.5 for amcl)."""


@dataclass(frozen=True, kw_only=True)
class MarkerLocalizerParams(FilterParams):
    """Range/bearing likelihood of detected ArUco markers at known positions.

    A detection at range r and bearing b, against the range r' and bearing b' a particle predicts,
    has the likelihood exp(-m²/2) + z_outlier with m² = ((r - r') / sigma_r)² + ((b - b') / sigma_b)²
    and sigma_r = sigma_range_m + sigma_range_per_m · r (the pose estimate of a marker worsens with
    distance); the floor z_outlier keeps one wrong detection from wiping out the cloud.
    """

    sigma_range_m: float = 0.05
    sigma_range_per_m: float = 0.05
    sigma_bearing_rad: float = 0.05
    z_outlier: float = 0.01

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.sigma_range_m <= 0.0 or self.sigma_bearing_rad <= 0.0 or self.sigma_range_per_m < 0.0:
            raise ValueError("marker noise sigmas must be > 0")
        if self.z_outlier < 0.0:
            raise ValueError("z_outlier must be >= 0")


ARUCO_PARAMS = MarkerLocalizerParams(
    particles=300,
    alphas=(0.1, 0.1, 0.1, 0.1),
    update_min_d_m=0.05,
    update_min_a_rad=0.05,
    resample_ess_ratio=0.5,
    sigma_range_m=0.05,
    sigma_range_per_m=0.05,
    sigma_bearing_rad=0.05,
    z_outlier=0.01,
    timeout_s=8.0,
)
"""aruco marker localization: markers are sparse and come and go with the view, so it corrects on
small motions (5 cm / 0.05 rad) to use every sighting, and waits 8 s without any known marker (about
2.8 m of dead reckoning at 0.35 m/s) before declaring itself lost."""


@dataclass(frozen=True)
class LocalizationEstimate:
    """What a localization node publishes: the pose, its uncertainty, a quality score and lost.

    ``covariance`` is the 3×3 (x, y, theta) covariance, row-major. ``quality`` in [0, 1] is the
    product of how tight the cloud is (1 - position_std / lost_std), how well the last observation
    fitted (fraction of beams within sigma_hit of a wall / of detections within 3 sigma) and how fresh
    it is (1 - age / timeout); it is 0 when lost.
    """

    stamp_s: float
    pose: Pose
    covariance: tuple[float, ...]
    position_std_m: float
    heading_std_rad: float
    since_observation_s: float
    quality: float
    lost: bool
    lost_reason: str | None  # "spread" or "timeout" when lost


# --------------------------------------------------------------------------------------------------
# The particle filter shared by all three
# --------------------------------------------------------------------------------------------------


def _widest_std(cov: FloatArray) -> float:
    """The standard deviation along the widest axis of an (x, y, theta) covariance's x-y part."""
    a, b, c = float(cov[0, 0]), float(cov[0, 1]), float(cov[1, 1])
    return math.sqrt(max(0.0, 0.5 * (a + c) + math.sqrt(0.25 * (a - c) ** 2 + b * b)))


class _ParticleFilter:
    """Particles, odometry prediction, resampling, the estimate and the lost rule; subclasses weigh."""

    def __init__(
        self,
        params: FilterParams,
        rng: np.random.Generator | int,
        initial_pose: Pose,
        initial_spread_m: float,
        initial_spread_rad: float,
        sensor_pose: Pose,
    ) -> None:
        self._params = params
        self._rng = _as_rng(rng)
        self._sensor = sensor_pose
        n = params.particles
        self._x: FloatArray = np.zeros(n)
        self._y: FloatArray = np.zeros(n)
        self._th: FloatArray = np.zeros(n)
        self._w: FloatArray = np.full(n, 1.0 / n)
        self.reset(initial_pose, initial_spread_m, initial_spread_rad, 0.0)

    @property
    def params(self) -> FilterParams:
        return self._params

    def reset(self, pose: Pose, spread_m: float = 0.1, spread_rad: float = 0.05, stamp_s: float = 0.0) -> None:
        """Scatter the particles around `pose` (Gaussian, standard deviations `spread_m`, `spread_rad`)."""
        n = self._params.particles
        self._x = pose.x + spread_m * self._rng.standard_normal(n)
        self._y = pose.y + spread_m * self._rng.standard_normal(n)
        self._th = wrap_angles(pose.theta + spread_rad * self._rng.standard_normal(n))
        self._w = np.full(n, 1.0 / n)
        self._pending = _AT_CENTRE  # odometry not yet applied, in the robot frame at the particles
        self._travel_d = 0.0  # distance and turn since the last correction
        self._travel_a = 0.0
        self._force_correction = True
        self._now_s = stamp_s
        self._last_observation_s = stamp_s
        self._last_fit = 1.0

    # --- time -------------------------------------------------------------------------------------

    def _advance(self, stamp_s: float) -> None:
        self._now_s = max(self._now_s, stamp_s)

    def _observed(self, stamp_s: float) -> None:
        self._advance(stamp_s)
        self._last_observation_s = max(self._last_observation_s, stamp_s)

    # --- prediction -------------------------------------------------------------------------------

    def predict(self, prev_odom: Pose, odom: Pose, stamp_s: float) -> None:
        """Move the cloud by the odometry motion prev_odom → odom (both in the odometry frame).

        Motion is accumulated and sampled through the motion model once it reaches the correction
        thresholds (or just before a correction), so the noise does not depend on the odometry rate.
        """
        self._advance(stamp_s)
        motion = relative(prev_odom, odom)
        self._pending = pending = compose(self._pending, motion)
        self._travel_d += math.hypot(motion.x, motion.y)
        self._travel_a += abs(motion.theta)
        if (math.hypot(pending.x, pending.y) >= self._params.update_min_d_m
                or abs(pending.theta) >= self._params.update_min_a_rad):
            self._apply_motion()

    def _apply_motion(self) -> None:
        """sample_motion_model_odometry (Probabilistic Robotics table 5.6, noise as amcl draws it)."""
        dx, dy, dth = self._pending.x, self._pending.y, self._pending.theta
        if dx == 0.0 and dy == 0.0 and dth == 0.0:
            return
        self._pending = _AT_CENTRE
        a1, a2, a3, a4 = self._params.alphas
        trans = math.hypot(dx, dy)
        rot1 = math.atan2(dy, dx) if trans >= 0.01 else 0.0
        rot2 = wrap_angle(dth - rot1)
        # Driving backwards is not a half turn: measure rotation noise against the nearer direction.
        rot1_n = min(abs(rot1), abs(wrap_angle(rot1 - math.pi)))
        rot2_n = min(abs(rot2), abs(wrap_angle(rot2 - math.pi)))
        n = self._params.particles
        normal = self._rng.standard_normal((3, n))
        r1 = rot1 - math.sqrt(a1 * rot1_n**2 + a2 * trans**2) * normal[0]
        tr = trans - math.sqrt(a3 * trans**2 + a4 * (rot1_n**2 + rot2_n**2)) * normal[1]
        r2 = rot2 - math.sqrt(a1 * rot2_n**2 + a2 * trans**2) * normal[2]
        heading = self._th + r1
        self._x = self._x + tr * np.cos(heading)
        self._y = self._y + tr * np.sin(heading)
        self._th = wrap_angles(heading + r2)

    # --- correction -------------------------------------------------------------------------------

    def _correction_due(self) -> bool:
        """After enough motion, or while the cloud is too wide to tell where the robot is: a robot
        stopped because it is lost would otherwise stay lost for want of motion (what amcl's
        no-motion update, which Nav2's recoveries request, is for)."""
        p = self._params
        return (self._force_correction or self._travel_d >= p.update_min_d_m or self._travel_a >= p.update_min_a_rad
                or self._position_std() > p.lost_std_m)

    def _position_std(self) -> float:
        """The cloud's spread: the standard deviation along its widest axis (m)."""
        return _widest_std(self._moments()[1])

    def _moments(self) -> tuple[Pose, FloatArray]:
        """The weighted mean pose (circular mean heading) and the (x, y, theta) covariance."""
        w = self._w
        mx, my = float(np.dot(w, self._x)), float(np.dot(w, self._y))
        mth = math.atan2(float(np.dot(w, np.sin(self._th))), float(np.dot(w, np.cos(self._th))))
        d = np.vstack((self._x - mx, self._y - my, wrap_angles(self._th - mth)))
        return Pose(mx, my, mth), (d * w) @ d.T

    def _sensor_poses(self) -> tuple[FloatArray, FloatArray, FloatArray]:
        c, s = np.cos(self._th), np.sin(self._th)
        sx, sy, sth = self._sensor.x, self._sensor.y, self._sensor.theta
        return self._x + c * sx - s * sy, self._y + s * sx + c * sy, self._th + sth

    def _correct(self, log_likelihood: FloatArray, fit_per_particle: FloatArray) -> None:
        """Weigh by the likelihood, record the fit, resample (low variance) when N_eff is low."""
        logw = np.log(np.maximum(self._w, 1e-300)) + log_likelihood
        best = float(logw.max())
        if not math.isfinite(best):  # nothing to learn from (cannot happen with z_rand, z_outlier > 0)
            return
        logw -= best
        w = np.exp(logw)
        w /= w.sum()
        self._w = w
        self._last_fit = float(np.clip(np.dot(w, fit_per_particle), 0.0, 1.0))
        self._travel_d = self._travel_a = 0.0
        self._force_correction = False
        n = self._params.particles
        if 1.0 / float(np.dot(w, w)) < self._params.resample_ess_ratio * n:
            self._resample()

    def _resample(self) -> None:
        """Low-variance (systematic) resampling, Probabilistic Robotics table 4.4."""
        n = self._params.particles
        positions = (self._rng.random() + np.arange(n)) / n
        cumulative = np.cumsum(self._w)
        cumulative[-1] = 1.0
        index = np.searchsorted(cumulative, positions, side="left")
        self._x, self._y, self._th = self._x[index], self._y[index], self._th[index]
        self._w = np.full(n, 1.0 / n)

    # --- output -----------------------------------------------------------------------------------

    def particles(self) -> FloatArray:
        """A copy of the cloud as an (N, 3) array of x, y, theta (for drawing and probes)."""
        return np.column_stack((self._x, self._y, self._th))

    def weights(self) -> FloatArray:
        return self._w.copy()

    def estimate(self, now_s: float | None = None) -> LocalizationEstimate:
        """Weighted mean pose (circular mean heading), covariance, quality and the lost verdict.

        `now_s` lets a caller that receives nothing at all (neither odometry nor observations) still
        see the timeout expire."""
        if now_s is not None:
            self._advance(now_s)
        mean, cov = self._moments()
        position_std = _widest_std(cov)
        heading_std = math.sqrt(max(0.0, float(cov[2, 2])))
        # The estimate is for now: compose the mean with the odometry not yet sampled into the cloud.
        pose = compose(mean, self._pending)
        p = self._params
        since = self._now_s - self._last_observation_s
        reason: str | None = None
        if position_std > p.lost_std_m:
            reason = "spread"
        elif since > p.timeout_s:
            reason = "timeout"
        quality = 0.0
        if reason is None:
            tight = 1.0 - position_std / p.lost_std_m
            fresh = 1.0 - since / p.timeout_s
            quality = min(1.0, max(0.0, tight * fresh * self._last_fit))
        return LocalizationEstimate(
            stamp_s=self._now_s,
            pose=pose,
            covariance=tuple(float(v) for v in cov.ravel()),
            position_std_m=position_std,
            heading_std_rad=heading_std,
            since_observation_s=since,
            quality=quality,
            lost=reason is not None,
            lost_reason=reason,
        )


# --------------------------------------------------------------------------------------------------
# amcl / mrpt
# --------------------------------------------------------------------------------------------------


class ScanLocalizer(_ParticleFilter):
    """Monte Carlo localization from a planar scan (lidar, or the kinect's depth turned into a scan).

    ``field`` is the map's likelihood field, or the map itself (its cached field is then used).
    ``sensor_pose`` is the scanner's pose in the robot frame (x forward, y left); the default puts it
    at the robot's centre, facing forward. Use ``AMCL_PARAMS`` or ``MRPT_PARAMS``.
    """

    def __init__(
        self,
        field: LikelihoodField | WorldMap,
        params: ScanLocalizerParams = AMCL_PARAMS,
        rng: np.random.Generator | int = 0,
        *,
        initial_pose: Pose = _AT_CENTRE,
        initial_spread_m: float = 0.1,
        initial_spread_rad: float = 0.05,
        sensor_pose: Pose = _AT_CENTRE,
    ) -> None:
        self._field = field if isinstance(field, LikelihoodField) else likelihood_field_for(field)
        self._scan_params = params
        self._beam_cache: dict[int, IntArray] = {}
        super().__init__(params, rng, initial_pose, initial_spread_m, initial_spread_rad, sensor_pose)

    @property
    def field(self) -> LikelihoodField:
        return self._field

    def _beams(self, count: int) -> IntArray:
        """Evenly spread beam indices, first and last included (amcl's subsampling)."""
        if count not in self._beam_cache:
            used = min(count, self._scan_params.max_beams)
            self._beam_cache[count] = np.unique(np.round(np.linspace(0, count - 1, used)).astype(np.intp))
        return self._beam_cache[count]

    def update(self, scan: LaserScan) -> bool:
        """Correct with a scan; True when it was used, False when unusable or not due (no motion)."""
        p = self._scan_params
        if len(scan.ranges) == 0:
            self._advance(scan.stamp_s)
            return False
        index = self._beams(len(scan.ranges))
        ranges = np.asarray(scan.ranges, dtype=np.float64)[index]
        valid = np.isfinite(ranges) & (ranges < scan.range_max) & (ranges >= scan.range_min)
        if int(np.count_nonzero(valid)) < p.min_valid_beams:
            self._advance(scan.stamp_s)
            return False
        self._observed(scan.stamp_s)
        if not self._correction_due():
            return False
        self._apply_motion()
        r = ranges[valid]
        angles = scan.angle_min + scan.angle_increment * index[valid].astype(np.float64)
        # Endpoints in the sensor frame, then in the map frame for every particle (N × B).
        bx, by = r * np.cos(angles), r * np.sin(angles)
        sx, sy, sth = self._sensor_poses()
        c, s = np.cos(sth)[:, None], np.sin(sth)[:, None]
        ex = sx[:, None] + c * bx - s * by
        ey = sy[:, None] + s * bx + c * by
        d = np.minimum(self._field.distance(ex, ey), p.max_distance_m)
        hit = np.exp(d * d * (-0.5 / (p.sigma_hit_m * p.sigma_hit_m)))
        pz = np.maximum(p.z_hit * hit + p.z_rand / scan.range_max, 1e-300)
        if p.likelihood == "product":
            log_likelihood: FloatArray = np.log(pz).sum(axis=1)
        else:  # amcl: weight 1 + sum of cubes
            log_likelihood = np.log1p((pz * pz * pz).sum(axis=1))
        fit = (d <= p.sigma_hit_m).mean(axis=1)
        self._correct(log_likelihood, fit)
        return True


# --------------------------------------------------------------------------------------------------
# aruco
# --------------------------------------------------------------------------------------------------


class MarkerLocalizer(_ParticleFilter):
    """Localization from ArUco marker detections (range and bearing to markers at known positions).

    A particle filter rather than an EKF: it shares the motion model, spread and lost rule with amcl
    and mrpt so the three are compared on equal terms, it copes with the strongly non-linear
    range/bearing model when the prior is wide (after a dark stretch), and it stays cheap (N × number of
    detections). Detections of marker ids the map does not have are ignored. ``markers`` are the known
    markers, or the map that has them. ``sensor_pose`` is the camera's pose in the robot frame.
    """

    def __init__(
        self,
        markers: Sequence[Marker] | WorldMap,
        params: MarkerLocalizerParams = ARUCO_PARAMS,
        rng: np.random.Generator | int = 0,
        *,
        initial_pose: Pose = _AT_CENTRE,
        initial_spread_m: float = 0.1,
        initial_spread_rad: float = 0.05,
        sensor_pose: Pose = _AT_CENTRE,
    ) -> None:
        known = markers.markers if isinstance(markers, WorldMap) else markers
        self._markers = {m.id: (m.position.x, m.position.y) for m in known}
        self._marker_params = params
        super().__init__(params, rng, initial_pose, initial_spread_m, initial_spread_rad, sensor_pose)

    def update(self, observation: MarkerObservation) -> bool:
        """Correct with the known markers seen; True when used, False when none known or not due."""
        known = [
            (d, self._markers[d.marker_id])
            for d in observation.detections
            if d.marker_id in self._markers and math.isfinite(d.range_m) and math.isfinite(d.bearing_rad)
            and d.range_m > 0.0
        ]
        if not known:
            self._advance(observation.stamp_s)
            return False
        self._observed(observation.stamp_s)
        if not self._correction_due():
            return False
        self._apply_motion()
        p = self._marker_params
        r = np.array([d.range_m for d, _ in known])
        b = np.array([d.bearing_rad for d, _ in known])
        mx = np.array([pos[0] for _, pos in known])
        my = np.array([pos[1] for _, pos in known])
        sx, sy, sth = self._sensor_poses()
        dx, dy = mx[None, :] - sx[:, None], my[None, :] - sy[:, None]
        range_error = (r[None, :] - np.hypot(dx, dy)) / (p.sigma_range_m + p.sigma_range_per_m * r)[None, :]
        bearing_error = wrap_angles(b[None, :] - (np.arctan2(dy, dx) - sth[:, None])) / p.sigma_bearing_rad
        m2 = range_error * range_error + bearing_error * bearing_error
        log_likelihood = np.log(np.maximum(np.exp(-0.5 * m2) + p.z_outlier, 1e-300)).sum(axis=1)
        fit = (m2 <= 9.0).mean(axis=1)
        self._correct(log_likelihood, fit)
        return True
