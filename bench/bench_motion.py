"""Motion learning: time to hover from scratch, then the PyBullet evaluation, as a table.

Trains the default curriculum's hover stage from scratch, as ``htamp stages=[motion]``
would (the composed ``motion`` group with each algorithm's option, ``motion=<algo>``, the
hover stage's learning-rate scale and noise;
``--paper``: the paper's motion settings instead, :func:`htamp.config.motion.paper_motion`), with a
quick torch-backend success check every few seconds (the stage's promotion check:
the lower success rate of flights without and with the 5 g payload), stops at the first
check >= ``--threshold`` (or at ``--seconds``), and evaluates that policy exactly
as docs/architecture.md section 4 says, in PyBullet: 100 hover episodes without and with
a 5 g payload held by suction. Fixed seeds; one row per algorithm and seed, then one per algorithm:
the seeds' median time to the passing check, its IQR and 95 % interval (a seed that
never passes counts as the time limit, so the median is then a lower bound, marked >=).

    .venv/bin/python bench/bench_motion.py                      # ddpg, seeds 0, 1, 2
    .venv/bin/python bench/bench_motion.py --algos ddpg td3 sac ppo apg --seeds 0 1 2 3 4
    .venv/bin/python bench/bench_motion.py --seeds 0 --seconds 120 off_policy.n_step=3 num_envs=512
    .venv/bin/python bench/bench_motion.py --paper --seeds 0       # the paper-size networks

Trailing ``key=value`` arguments override :class:`htamp.config.motion.MotionConfig`
(OmegaConf dot-list, on top of the composed group or, with ``--paper``, the paper's settings);
``--set`` passes an ``htamp`` (Hydra) override to the composition. ``time s`` is
wall-clock training time to the passing check, evaluation excluded (the checks cost
~0.3-1 s each, counted separately in ``checks s``). Run it on an idle machine: the
2-core development machine is shared, and one torch thread is used on purpose (see
bench/bench_physics.py).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import torch
from table import composed_config, motion_groups, with_overrides

from htamp.config.curriculum import LEARNER_SETTINGS
from htamp.config.motion import MotionAlgo, MotionConfig, paper_motion
from htamp.config.robot import RobotConfig
from htamp.config.sim import SimConfig
from htamp.config.store import typed_group
from htamp.learn.callback import StopWhen
from htamp.motion.evaluate import evaluate_hover
from htamp.motion.train import build_learner, hover_score
from htamp.motion.training_env import make_training_env, stage_env_config
from htamp.stats.seeds import summarize
from htamp.tracking.provenance import peak_rss_mb


def default_setup(hydra_overrides: list[str]) -> tuple:
    """What ``htamp stages=[motion]`` trains its hover stage with: the composed motion,
    robot and sim groups (the scenario's workspace) and the first hover stage's DDPG/TD3
    settings (``lr_scale``, ``noise_sigma``)."""
    cfg = composed_config(hydra_overrides)
    motion, robot, sim, _ = motion_groups(cfg)
    stages = typed_group(cfg, "curriculum").stages
    hover = next((s for s in stages if s.env == "htamp/QuadHover-v0"), None)
    return motion, robot, sim, hover.learner_settings() if hover is not None else {}


def run(
    seed: int,
    motion: MotionConfig,
    robot: RobotConfig,
    sim: SimConfig,
    settings: dict[str, float],
    args: argparse.Namespace,
) -> dict:
    """Train from scratch until the quick check passes; evaluate in PyBullet. ``settings``:
    the hover stage's learner settings (see :func:`default_setup`), those the algorithm takes."""
    algo = MotionAlgo(motion.algo)
    settings = {k: v for k, v in settings.items() if algo.value in LEARNER_SETTINGS[k]}
    threshold, seconds, every_s = args.threshold, args.seconds, args.every
    torch.manual_seed(seed)
    env_cfg = stage_env_config(motion.env, "htamp/QuadHover-v0")
    env = make_training_env(motion, env_cfg, robot, sim, seed)
    learner = build_learner(motion, seed)
    start = time.perf_counter()
    state = {"checks_s": 0.0, "next": every_s, "score": 0.0, "time": float("nan")}

    def should_stop(episodes: int) -> bool:
        now = time.perf_counter() - start - state["checks_s"]
        if now < state["next"] and now < seconds:
            return False
        state["next"] = now + every_s
        t0 = time.perf_counter()
        score = hover_score(learner.policy(), env_cfg, robot, sim, motion, seed + 1000)
        state["checks_s"] += time.perf_counter() - t0
        state["score"] = score
        print(f"  {algo.value} seed {seed}  t={now:6.1f}s  success={score:.3f}", flush=True)
        if score >= threshold:
            state["time"] = now
            return True
        return now >= seconds

    result = learner.train(
        env,
        max_episodes=10**9,
        callback=StopWhen(should_stop),
        check_every=25,
        seed=seed,
        **settings,
    )
    policy = learner.policy(meta={"bench": "bench_motion", "seed": seed})
    row = {
        "algo": algo.value,
        "seed": seed,
        "time s": state["time"],
        "checks s": state["checks_s"],
        "updates": result.updates,
        "env steps M": result.env_steps / 1e6,
        "episodes": len(result.episode_returns),
        "torch success": state["score"],
    }
    for label, payload in (("", 0.0), (" 5 g", motion.eval.payload_kg)):
        res = evaluate_hover(policy, env_cfg, robot, sim, motion.eval, payload_kg=payload)
        row[f"PyBullet success{label}"] = res.success_rate
        row[f"final err m{label}"] = res.final_error_m
    if args.save:
        policy.spec["meta"]["row"] = row
        policy.save(f"{args.save}_{algo.value}_seed{seed}.pt")
    return row


def main() -> None:
    """Parse arguments, run every seed, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument(
        "--algos", nargs="+", default=["ddpg"], help="motion.algo values (ddpg td3 sac ppo apg)"
    )
    parser.add_argument(
        "--threshold", type=float, default=0.95, help="torch-check success to stop at"
    )
    parser.add_argument("--seconds", type=float, default=180.0, help="training time limit per seed")
    parser.add_argument(
        "--every", type=float, default=5.0, help="seconds of training between checks"
    )
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--save", default=None, help="write each policy to SAVE_seed<k>.pt")
    parser.add_argument(
        "--paper",
        action="store_true",
        help="the paper's motion settings (paper_motion: 2x64 networks, 12-D state) instead of htamp's",
    )
    parser.add_argument("--set", action="append", default=[], help="an htamp (Hydra) override")
    parser.add_argument(
        "overrides", nargs="*", help="MotionConfig dot-list, e.g. off_policy.n_step=3"
    )
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    rows = []
    chosen = any(o.startswith("motion=") for o in args.set)  # a motion option named by --set
    for algo in args.algos:
        if args.paper:
            base = paper_motion()
            robot, sim, settings = RobotConfig(), SimConfig(), {}
        else:  # the algorithm's motion option, as `htamp motion=<algo>` composes it
            base, robot, sim, settings = default_setup(
                args.set if chosen else [f"motion={algo}", *args.set]
            )
        motion: MotionConfig = with_overrides(base, [*args.overrides, f"algo={algo}"])
        rows += [run(s, motion, robot, sim, settings, args) for s in args.seeds]
    keys = list(rows[0])
    print("\n| " + " | ".join(keys) + " |\n|" + "---|" * len(keys))
    for r in rows:
        print(
            "| "
            + " | ".join(f"{v:.3g}" if isinstance(v, float) else str(v) for v in r.values())
            + " |"
        )
    print(
        "\n| algo | seeds passed | time s: median | IQR | 95 % CI of the mean | PyBullet success (5 g): median |"
    )
    print("|---|---|---|---|---|---|")
    for algo in args.algos:
        mine = [r for r in rows if r["algo"] == algo]
        times = [r["time s"] for r in mine]
        passed = sum(not math.isnan(t) for t in times)
        spread = summarize([args.seconds if math.isnan(t) else t for t in times])
        bound = "" if passed == len(mine) else ">= "
        ci = f"{spread.ci95_low:.0f}-{spread.ci95_high:.0f}" if passed == len(mine) else "-"
        low = statistics.median(min(r["PyBullet success"], r["PyBullet success 5 g"]) for r in mine)
        print(
            f"| {algo} | {passed}/{len(mine)} | {bound}{spread.median:.0f} | "
            f"{spread.q25:.0f}-{spread.q75:.0f} | {ci} | {low:.2f} |"
        )
    print(
        f"\npeak RSS {peak_rss_mb():.0f} MB; "
        f"{'the paper settings' if args.paper else 'htamp config'}; stage settings "
        f"{settings or 'none'}; overrides: {' '.join(args.set + args.overrides) or 'none'}"
    )


if __name__ == "__main__":
    main()
