"""The ``mission`` config group: :class:`MissionConfig` and its typed parts.

Pure dataclasses with OmegaConf-friendly field types, so that Hydra type-checks every value.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from htamp.config.checks import require
from htamp.config.sim import RenderConfig, WorldConfig


class CollisionResponse(str, Enum):
    """What two robots do when they come closer than the safety distance."""

    retreat = "retreat"
    """Both abort their primitive and fly back to where they started the step, so a
    colliding robot's action has no effect (docs/architecture.md section 5)."""
    ignore = "ignore"
    """Record the collision and carry on (physical contact may still crash them)."""


class DropSlotRule(str, Enum):
    """Which free slot of a table a drop uses."""

    start_free_first = "start_free_first"
    """Slots that were empty when the mission started first (index order), then any free
    slot: deliveries land on the goal table's own free lane, as in the paper's figure 7
    (setting A's paths cross mid-aisle, setting B's run in parallel lanes)."""
    first_free = "first_free"
    """The free slot of lowest index, including those emptied by picks during the mission."""


class CollisionCombine(str, Enum):
    """How the measured collision rates of the at-risk situations (opposite moves, converging
    moves, two robots at one table) become one p_collision."""

    max = "max"
    """The largest of the rates (conservative: the task level avoids every situation if
    one is dangerous)."""
    pooled = "pooled"
    """Collisions over trials, the situations together."""


@dataclass
class PidConfig:
    """Cascaded position / attitude controller on rotor commands (``mission.controller=pid``).

    Outer loop: a PID on position gives a desired acceleration, hence a thrust vector.
    Inner loop: a geometric attitude PD (Lee et al. 2010) turns the thrust direction and a
    yaw of 0 into body torques. The wrench goes through the inverse of the rotor mixer to
    rotor speeds, then to normalised actions. Gains are per unit mass / inertia, so the same
    numbers suit any airframe with the cf2x's bandwidth.
    """

    kp_pos: list[float] = field(default_factory=lambda: [12.0, 12.0, 27.0])
    """Position gain per axis x, y, z ((m/s^2) / m)."""
    kd_pos: list[float] = field(default_factory=lambda: [6.0, 6.0, 9.0])
    """Velocity gain per axis ((m/s^2) / (m/s))."""
    ki_pos: list[float] = field(default_factory=lambda: [2.0, 2.0, 27.0])
    """Integral gain per axis ((m/s^2) / (m s)); z carries a payload's weight."""
    integral_limit: float = 0.2
    """Bound on each axis of the integrated position error (m s)."""
    max_tilt_deg: float = 30.0
    """Largest commanded tilt of the thrust vector from vertical (deg)."""
    max_accel: float = 6.0
    """Bound on the commanded horizontal acceleration (m/s^2)."""
    kp_att: float = 300.0
    """Attitude gain (rad/s^2 per rad of attitude error)."""
    kd_att: float = 30.0
    """Body-rate damping (rad/s^2 per rad/s)."""
    ki_att: float = 1000.0
    """Roll/pitch integral gain (rad/s^2 per rad s): an off-centre payload is a steady
    torque that a PD alone would balance with a tilt, i.e. a drift."""
    att_integral_limit: float = 0.05
    """Bound on each axis of the integrated roll/pitch error (rad s)."""
    kp_yaw: float = 60.0
    """Yaw gain (rad/s^2 per rad); lower, since yaw authority is small."""
    kd_yaw: float = 12.0
    """Yaw-rate damping (rad/s^2 per rad/s)."""

    def __post_init__(self) -> None:
        """Gains are three per axis and non-negative."""
        for name in ("kp_pos", "kd_pos", "ki_pos"):
            values = getattr(self, name)
            if len(values) != 3 or min(values) < 0:
                raise ValueError(f"mission.pid.{name} must be 3 non-negative numbers, got {values}")
        if not 0 < self.max_tilt_deg < 90:
            raise ValueError(
                f"mission.pid.max_tilt_deg must be in (0, 90), got {self.max_tilt_deg}"
            )


@dataclass
class GeometricConfig:
    """Geometric tracking controller on SE(3) (Lee, Leok and McClamroch 2010), the
    classical baseline ``mission.controller=geometric`` (also evaluated by the motion stage
    beside the learned policy, on the same circle).

    Position loop: ``a = -kx e_x - kv e_v - ki int(e_x) + a_d + g e3``, with
    ``kx = w_p^2``, ``kv = 2 z_p w_p`` (per unit mass). Attitude loop: ``M = J(-kR e_R -
    kW e_W) + W x JW - J(hat(W) R^T R_d W_d)`` with ``kR = w_a^2``, ``kW = 2 z_a w_a`` (per
    unit inertia; yaw with its own frequency), ``e_W = W - R^T R_d W_d``. The controller
    sees what the policy sees (target position and velocity, no acceleration): ``a_d`` and
    ``W_d`` come from finite differences of the target velocity and of ``R_d`` over one
    control step, and the ``dW_d/dt`` term of the paper is left out. The z integral (an
    extension, after Goodarzi, Lee and Lee 2015) takes up a payload's weight. The thrust
    vector's tilt is bounded, and rotor speeds are clipped to the cf2x's range.
    Defaults were picked by ``tools/tune_geometric.py`` (its docstring says how).
    """

    pos_freq: float = 5.0
    """Natural frequency of the position loop, w_p (rad/s)."""
    pos_damping: float = 0.7
    """Damping ratio of the position loop, z_p."""
    ki_z: float = 20.0
    """Integral gain on the height error ((m/s^2) / (m s)); 0: Lee's original law."""
    integral_limit: float = 0.2
    """Bound on the integrated height error (m s)."""
    att_freq: float = 40.0
    """Natural frequency of the roll/pitch loop, w_a (rad/s)."""
    att_damping: float = 0.9
    """Damping ratio of the attitude loop, z_a."""
    yaw_freq: float = 8.0
    """Natural frequency of the yaw loop (rad/s); lower, since yaw authority is small."""
    feedforward: bool = True
    """Use the reference acceleration and angular velocity (finite differences)."""
    max_tilt_deg: float = 65.0
    """Largest tilt of the commanded thrust vector from vertical (deg)."""
    max_pos_error: float = 1.0
    """A target farther than this is approached as if it were this far (m): the demand
    stays within what the airframe can do."""
    thrust_share: float = 0.95
    """Fraction of the rotors' full thrust the position loop may command; the rest is
    left for the attitude torques."""

    def __post_init__(self) -> None:
        """Frequencies positive, damping and integral non-negative, tilt in (0, 90)."""
        require("mission.geometric", self, "positive", "pos_freq", "att_freq", "yaw_freq")
        require(
            "mission.geometric",
            self,
            ">= 0",
            "pos_damping",
            "att_damping",
            "ki_z",
            "integral_limit",
        )
        require("mission.geometric", self, "positive", "max_pos_error")
        require("mission.geometric", self, "in (0, 1]", "thrust_share")
        if not 0 < self.max_tilt_deg < 90:
            raise ValueError(
                f"mission.geometric.max_tilt_deg must be in (0, 90), got {self.max_tilt_deg}"
            )


@dataclass
class TrimConfig:
    """Slow reference trim around the learned motion policy (``mission.controller=policy``).

    A deterministic policy over the error state settles at a fixed offset from its target
    (6 cm for the shipped one, up to 25 cm with an off-centre payload: nothing in a 12-D error state tells
    it about a steady disturbance). Suction reaches only millimetres, so the mission shifts
    each robot's reference by an integrated error, ``offset += gain * (target - position) * dt``,
    clipped to ``limit``, while the reference is slow (``max_ref_speed``); the policy still
    flies, it is only given a corrected point to chase. ``gain = 0`` flies the raw policy.
    """

    gain: float = 1.0
    """Integral gain (1/s): the offset converges with time constant about 1/gain. The
    shipped policy's position loop is slow (about 1 s): 2/s sets up a limit cycle, 0.5/s settles too late for a 20 s step."""
    limit: float = 0.3
    """Largest offset norm (m)."""
    max_ref_speed: float = 0.2
    """The offset integrates only while the reference moves slower than this (m/s), so
    lag on fast legs does not wind it up."""

    def __post_init__(self) -> None:
        """Non-negative gain and bounds."""
        require("mission.trim", self, ">= 0", "gain", "limit", "max_ref_speed")


@dataclass
class FlightConfig:
    """How primitives become waypoints and when a waypoint counts as reached."""

    cruise_speed: float = 0.8
    """Speed of the reference point along horizontal legs (m/s)."""
    vertical_speed: float = 0.5
    """Speed of the reference point on climbs and descents (m/s)."""
    accel: float = 1.0
    """The reference speeds up and slows down at this rate (m/s^2), stopping exactly at
    each waypoint, so that the controller is never asked for a velocity step."""
    approach_speed: float = 0.15
    """Speed of the reference on the last ``approach_distance`` of a descent to a slot (m/s)."""
    approach_distance: float = 0.08
    """Length of the slow final part of a descent (m)."""
    waypoint_tolerance: float = 0.04
    """A waypoint is reached when the robot is this close to it (m) ..."""
    settle_speed: float = 0.15
    """... and slower than this (m/s)."""
    engage_gap: float = 0.004
    """Pick: the descent aims the robot's collision shape this far above the object's top (m);
    within the suction reach, so the gripper engages while hovering."""
    engage_timeout_s: float = 1.5
    """Pick: time to wait at the bottom of the descent for suction to catch (s); then the
    pick has failed and the robot climbs empty."""
    drop_clearance: float = 0.005
    """Drop: the held object's underside is brought this far above the table top (m)."""
    release_settle_s: float = 0.3
    """Drop: hover this long after releasing before climbing (s)."""
    wait_s: float = 1.0
    """Duration of a ``wait`` (and of an action that cannot be attempted), so that a step in
    which every robot waits still advances the clock (s)."""
    drop_slots: DropSlotRule = DropSlotRule.start_free_first
    """Which free slot a drop uses (and a loaded move flies to)."""
    lane_offset: float = 0.0
    """Moves fly this far to the right of the straight line between tables (a traffic
    rule; m). 0 flies straight, so robots meeting in one lane collide."""


@dataclass
class SafetyConfig:
    """Collision and crash detection."""

    safety_distance: float = 0.15
    """Two robots whose centres come closer than this collide (m); their physical contact
    (collision shapes touching) counts too. The cf2x's discs touch at 0.12 m."""
    response: CollisionResponse = CollisionResponse.retreat
    """What colliding robots do."""
    crash_tilt_deg: float = 75.0
    """A robot tilted further than this has crashed: the mission ends, failed (deg)."""
    step_time_limit_s: float = 20.0
    """Simulated time a task-level step may take; a robot still busy then has failed its
    action and holds where it is (s)."""


@dataclass
class RecordingConfig:
    """Video and snapshots of a mission (headless TinyRenderer frames)."""

    fps: float = 10.0
    """Frames per simulated second in the video (and its playback rate)."""
    format: str = "auto"
    """``mp4`` (needs imageio-ffmpeg), ``gif``, or ``auto``: mp4 when imageio-ffmpeg imports."""
    max_frames: int = 2000
    """Frames kept at most (later frames are skipped) so a stuck mission cannot fill the disk."""
    camera: RenderConfig = field(
        default_factory=lambda: RenderConfig(
            width=448,
            height=336,
            distance=2.7,
            yaw_deg=15.0,
            pitch_deg=-50.0,
            target=[0.0, 0.0, 0.45],
        )
    )
    """The mission camera: both tables, close enough to see 3 cm objects (about 25 ms a frame)."""

    def __post_init__(self) -> None:
        """A video needs a positive frame rate."""
        require("mission.recording", self, "positive", "fps")


@dataclass
class EstimateConfig:
    """Measured uncertainty (``uncertainty=measured``): trials flown in PyBullet."""

    trials: int = 8
    """The budget: trials per measured case, i.e. per delivery (a pick, the move and the drop
    of one misplaced object), per pair of deliveries flown at once (every pair of delivery
    lanes, :func:`htamp.mission.lanes.move_pairs`) and per table where two
    robots pick at once. Paper setting A or B at 8: 120 trials, ~770 s simulated, ~25 s wall."""
    start_jitter: float = 0.03
    """Each trial starts the robots uniformly within +-this of their nominal start, per
    axis (m): the spread a previous primitive leaves; without it PyBullet repeats itself."""
    collision_combine: CollisionCombine = CollisionCombine.max
    """How the at-risk situations' collision rates make ``p_collision``."""
    confidence: float = 0.95
    """Level of the Wilson score intervals in the report."""
    seed: int = 0
    """Seed of the trial jitter (added to the run's seed)."""

    def __post_init__(self) -> None:
        """A budget needs at least one trial."""
        require("mission.estimate", self, ">= 1", "trials")
        require("mission.estimate", self, "in (0, 1)", "confidence")


class ControllerKind(str, Enum):
    """Low-level controller flying the mission."""

    policy = "policy"
    policy_h = "policy_h"
    pid = "pid"
    geometric = "geometric"

    @property
    def learned(self) -> bool:
        """Flies the learned motion policy (in torch, or compiled from its C header)."""
        return self in (ControllerKind.policy, ControllerKind.policy_h)


@dataclass
class MissionConfig:
    """Hierarchical mission execution in PyBullet (paper figure 7)."""

    missions: int = 20
    """Missions flown per configuration."""
    time_limit_s: float = 120.0
    """Simulated time after which a mission counts as failed (s)."""
    controller: ControllerKind = ControllerKind.policy
    """``policy`` flies the learned motion policy (all robots share it); ``policy_h`` the
    same policy through its exported C header, compiled and called in the loop; ``pid`` the
    cascaded PID baseline of ``mission.pid``; ``geometric`` the SE(3) tracking controller
    of ``mission.geometric`` (Lee et al. 2010)."""
    cruise_height: float = 1.0
    """Height above the floor at which robots fly between tables (m)."""
    video: bool = True
    """Record a video of the first mission of each configuration."""
    snapshots: bool = True
    """Save frames of the first mission's start, middle and end as a figure."""
    start_jitter: float = 0.02
    """Each mission starts every robot uniformly within +-this of its start point, per axis
    (m), so that repeated missions differ (PyBullet is deterministic)."""
    rest_tolerance: float = 0.01
    """An object rests on a table when its lowest point is within this of the top and its
    centre over the top (m); one neither held nor resting fails the mission."""
    flight: FlightConfig = field(default_factory=FlightConfig)
    """Waypoints of the primitives and their tolerances."""
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    """Collision and crash detection, per-step time limit."""
    trim: TrimConfig = field(default_factory=TrimConfig)
    """Reference trim of the learned policy (``controller=policy``)."""
    pid: PidConfig = field(default_factory=PidConfig)
    """Gains of the PID baseline controller."""
    geometric: GeometricConfig = field(default_factory=GeometricConfig)
    """Gains of the geometric tracking controller."""
    recording: RecordingConfig = field(default_factory=RecordingConfig)
    """Video settings."""
    estimate: EstimateConfig = field(default_factory=EstimateConfig)
    """Budget of the measured-uncertainty flights."""
    world: WorldConfig = field(default_factory=WorldConfig)
    """How the scenario becomes the PyBullet warehouse the missions fly in (start
    altitude, colours, friction, the suction grippers)."""

    def __post_init__(self) -> None:
        """Counts and limits must be positive, naming the key."""
        require("mission", self, ">= 1", "missions")
        require("mission", self, "positive", "time_limit_s", "cruise_height")
