"""Ground effect, rotor drag and downwash: htamp against the published formulas.

The same open-loop rotor commands (hover speed with a 2 % sinusoid per rotor, 1 s at
240 Hz physics) are flown through htamp's two backends (PyBullet, and torch in float64)
and through a reference written here from the published equations, robot by robot as
gym-pybullet-drones' ``BaseAviary`` writes them (``_groundEffect``, ``_drag``,
``_downwash``, its cf2x constants), integrated with the semi-implicit Euler step both
backends use. Each row gives the largest position difference from the reference after
1 s, and how far the effect itself moved the robots (reference with the effect against
without), so that an agreement is not read off an effect too small to see.

A second table flies the shipped motion policy (alone, without the mission's trim) to
hover targets 3 to 30 cm above the floor for 5 s, with and without the ground effect:
the final distance and height error show how much of the extra thrust the policy's
state feedback leaves as an offset.

Two rows differ by design (``htamp.sim.aero``'s docstring): gym-pybullet-drones
multiplies the drag coefficients with the world-frame velocity, htamp with the body-frame
one (the two agree while level), and htamp leaves out downwash where the fitted wake
width is not positive (vertical separations under 0.69 m).

    .venv/bin/python bench/bench_aero.py
"""

from __future__ import annotations

import math

import numpy as np
import torch
from table import print_table

from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.sim.aero import FLOOR, table_surfaces
from htamp.sim.bullet import connect_direct, disconnect
from htamp.sim.dynamics import TorchQuads
from htamp.sim.params import QuadParams
from htamp.sim.pybullet_quad import PyBulletQuads
from htamp.sim.rotations import euler_to_quat

SECONDS = 1.0
TABLE = table_surfaces([(0.0, 0.0, 1.0, 0.6, 0.5)])


def _rotation(q: np.ndarray) -> np.ndarray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _ground_below(point: np.ndarray, surfaces: np.ndarray) -> float:
    tops = [s[4] for s in surfaces if s[0] <= point[0] <= s[1] and s[2] <= point[1] <= s[3]]
    return max((t for t in tops if t <= point[2]), default=-math.inf)


def reference(
    prm: QuadParams, sim: SimConfig, start: dict, rpm, surfaces, htamp_conventions: bool = False
) -> np.ndarray:
    """Final (n, 3) positions by the published formulas, one robot at a time; with
    ``htamp_conventions`` the drag acts on the body-frame velocity and the downwash only
    where the wake width is positive."""
    a, dt = RobotConfig().aero, prm.physics_dt
    radius, coeff = a.prop_radius, a.ground_effect_coeff
    clip = 0.25 * radius * math.sqrt(15 * coeff / 4)  # GND_EFF_H_CLIP
    c1, c2, c3 = a.downwash_coeffs
    pos, vel = start["pos"].copy(), start["vel"].copy()
    quat, omega = start["quat"].copy(), start["angvel"].copy()  # omega: body frame
    inertia = prm.inertia
    steps = round(SECONDS / dt)
    for k in range(steps):
        w = rpm(k // prm.substeps)
        new = []
        for i in range(len(pos)):
            rot = _rotation(quat[i])
            forces = prm.kf * w[i] ** 2
            if sim.ground_effect:
                props = pos[i] + prm.rotor_positions @ rot.T
                heights = np.array([p[2] - _ground_below(p, surfaces) for p in props])
                heights = np.clip(heights, clip, np.inf)
                roll = math.atan2(rot[2, 1], rot[2, 2])
                pitch = math.asin(-rot[2, 0])
                if abs(roll) < math.pi / 2 and abs(pitch) < math.pi / 2:
                    forces = forces + prm.kf * w[i] ** 2 * coeff * (radius / (4 * heights)) ** 2
            force = rot @ [0.0, 0.0, forces.sum()] - [0.0, 0.0, prm.mass * prm.gravity]
            rp = prm.rotor_positions
            torque = np.array(
                [
                    (forces * rp[:, 1]).sum(),
                    -(forces * rp[:, 0]).sum(),
                    (prm.rotor_spin * prm.km * w[i] ** 2).sum(),
                ]
            )
            if sim.rotor_drag:  # gym-pybullet-drones: the coefficients times the world velocity
                k_drag = np.array(a.drag_coeff) * (w[i] * 2 * math.pi / 60).sum()
                if htamp_conventions:
                    force = force - rot @ (k_drag * (rot.T @ vel[i]))
                else:
                    force = force - k_drag * vel[i]
            if sim.downwash:
                for j in range(len(pos)):
                    dz = pos[j, 2] - pos[i, 2]
                    dxy = np.linalg.norm(pos[j, :2] - pos[i, :2])
                    beta = c2 * dz + c3
                    if dz > 0 and dxy < 10 and (beta > 0 or not htamp_conventions):
                        alpha = c1 * (radius / (4 * dz)) ** 2
                        force = force + rot @ [
                            0.0,
                            0.0,
                            -alpha * math.exp(-0.5 * (dxy / beta) ** 2),
                        ]
            new.append((force, torque))
        for i, (force, torque) in enumerate(new):
            vel[i] = vel[i] + dt * force / prm.mass
            omega[i] = omega[i] + dt * (torque - np.cross(omega[i], inertia * omega[i])) / inertia
            pos[i] = pos[i] + dt * vel[i]
            quat[i] = _integrate(quat[i], omega[i], dt)
    return pos


def _integrate(q: np.ndarray, omega: np.ndarray, dt: float) -> np.ndarray:
    """q * (sin(h) w/|w|, cos(h)), h = |w| dt / 2."""
    h = np.linalg.norm(omega) * dt / 2
    v = omega / np.linalg.norm(omega) * math.sin(h) if h > 0 else np.zeros(3)
    qv, qw = q[:3], q[3]
    out = np.concatenate([qw * v + math.cos(h) * qv + np.cross(qv, v), [qw * math.cos(h) - qv @ v]])
    return out / np.linalg.norm(out)


def htamp_flight(backend: str, prm, robot, sim, start, rpm, surfaces, shared) -> np.ndarray:
    """Final (n, 3) positions flown by one of htamp's backends."""
    n = len(start["pos"])
    world = {"surfaces": surfaces, "shared_airspace": shared}
    angvel_world = np.stack(
        [_rotation(q) @ w for q, w in zip(start["quat"], start["angvel"], strict=True)]
    )
    if backend == "pybullet":
        client = connect_direct(sim)
        quads = PyBulletQuads(prm, robot, client, n, **world)
        quads.reset(np.arange(n), start["pos"], start["quat"], start["vel"], angvel_world)
        for k in range(round(SECONDS * sim.control_hz)):
            quads.step(rpm(k))
        out = quads.state().pos.copy()
        disconnect(client)
        return out
    tq = TorchQuads(prm, n, dtype=torch.float64, **world)
    tq.reset(
        torch.arange(n),
        *(torch.as_tensor(x) for x in (start["pos"], start["quat"], start["vel"], angvel_world)),
    )
    for k in range(round(SECONDS * sim.control_hz)):
        tq.step(torch.as_tensor(rpm(k)))
    return tq.state().pos.numpy().copy()


def _start(pos, rpy=None, vel=None) -> dict:
    pos = np.asarray(pos, dtype=float)
    n = len(pos)
    rpy = np.zeros((n, 3)) if rpy is None else np.radians(np.asarray(rpy, dtype=float))
    return {
        "pos": pos,
        "quat": euler_to_quat(rpy),
        "vel": np.zeros((n, 3)) if vel is None else np.asarray(vel, dtype=float),
        "angvel": np.zeros((n, 3)),
    }


CASES = [
    # name, effects, start, surfaces, one airspace
    ("ground effect, floor, z = 3 / 5 / 10 cm", "ground_effect",
     _start([[0, 0, 0.03], [1, 0, 0.05], [2, 0, 0.10]]), FLOOR, False),
    ("ground effect, on a table's edge, 4 cm", "ground_effect",
     _start([[0.5, 0.0, 0.54]]), TABLE, False),
    ("rotor drag, level, 2 m/s", "rotor_drag",
     _start([[0, 0, 1.5]], vel=[[2.0, 1.0, 0.0]]), FLOOR, False),
    ("rotor drag, rolled 20 deg, 2 m/s", "rotor_drag",
     _start([[0, 0, 1.5]], rpy=[[20.0, 0.0, 0.0]], vel=[[2.0, 1.0, 0.0]]), FLOOR, False),
    ("downwash, 1 m below, 2 cm aside", "downwash",
     _start([[0, 0, 1.0], [0.02, 0, 2.0]]), FLOOR, True),
    ("downwash, 0.4 m below", "downwash",
     _start([[0, 0, 1.0], [0.0, 0, 1.4]]), FLOOR, True),
    ("all three, 4 robots, table", "ground_effect rotor_drag downwash",
     _start([[0.45, 0, 0.56], [0.45, 0.02, 1.36], [-1, 0.5, 0.06], [-1, 0.55, 0.9]]), TABLE, True),
]  # fmt: skip


def main() -> None:
    robot = RobotConfig()
    rows = []
    for name, effects, start, surfaces, shared in CASES:
        flags = {e: True for e in effects.split()}
        sim, off = SimConfig(**flags), SimConfig()
        prm = QuadParams.from_config(robot, sim)
        n = len(start["pos"])
        phases = np.arange(4 * n).reshape(n, 4)

        def rpm(k: int, prm=prm, phases=phases) -> np.ndarray:
            return prm.hover_rpm * (1 + 0.02 * np.sin(2 * math.pi * k / 24 + phases))

        ref = reference(prm, sim, start, rpm, surfaces)
        ours = reference(prm, sim, start, rpm, surfaces, htamp_conventions=True)
        ref_off = reference(QuadParams.from_config(robot, off), off, start, rpm, surfaces)
        flights = [
            htamp_flight(b, prm, robot, sim, start, rpm, surfaces, shared)
            for b in ("torch", "pybullet")
        ]
        diffs = [np.abs(f - r).max() for r in (ref, ours) for f in flights]
        rows.append([name, f"{np.abs(ref - ref_off).max():.3g}", *(f"{d:.2g}" for d in diffs)])
    print(f"Open-loop rotor commands, {SECONDS:g} s; largest position difference (m)")
    columns = ["case", "effect moved by", "torch f64 vs published", "pybullet vs published"]
    print_table([*columns, "torch f64, same conventions", "pybullet, same conventions"], rows)
    print("\nThe shipped policy hovering near the floor, 5 s from rest at the target (cm)")
    print_table(
        [
            "target height",
            "error, effect off",
            "height error, off",
            "error, on",
            "height error, on",
        ],
        [[f"{h * 100:.0f}", *(f"{v * 100:.2f}" for v in hover_errors(h))] for h in HOVER_HEIGHTS],
    )


HOVER_HEIGHTS = (0.03, 0.05, 0.10, 0.30)


def hover_errors(height: float) -> list[float]:
    """Final distance and height error (robot above target > 0) of the shipped policy
    hovering at ``height`` above the floor, ground effect off and on."""
    from htamp.envs.motion import QuadHover
    from htamp.learn.policy import load_policy
    from htamp.motion.pretrained import PACKAGED_POLICY

    policy = load_policy(PACKAGED_POLICY)
    out = []
    for on in (False, True):
        env = QuadHover(sim=SimConfig(ground_effect=on))
        point = [0.2, -0.1, height]
        obs, _ = env.reset(seed=0, options={"position": point, "target": point})
        for _ in range(env.max_episode_steps - 1):
            obs, _, terminated, _, info = env.step(policy(obs[None])[0])
            if terminated:
                break
        env.close()
        offset = info["position"] - info["target"]
        out += [float(np.linalg.norm(offset)), float(offset[2])]
    return out


if __name__ == "__main__":
    main()
