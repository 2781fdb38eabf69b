"""One DDPG/TD3 update, eager against ``torch.compile`` (``motion.off_policy.compile``),
side by side in one process: the default curriculum's networks (2 x 128, 15 inputs) at
batch 256, one torch thread. Blocks of updates alternate between the two learners (the
same weights and batches), so a shared machine's load falls on both alike; the compile
time is reported apart, and the two learners' weights after the same updates are compared.

    .venv/bin/python bench/bench_update.py
    .venv/bin/python bench/bench_update.py --algo td3 --blocks 20 --per-block 200
"""

from __future__ import annotations

import argparse
import copy
import statistics
import time

import torch
from table import print_table

from htamp.config.motion import MotionAlgo, OffPolicyConfig
from htamp.learn.actor_critic import ActorCritic


def _batch(gen: torch.Generator, size: int, obs_dim: int) -> dict[str, torch.Tensor]:
    def rand(*shape: int) -> torch.Tensor:
        return torch.randn(*shape, generator=gen)

    return {
        "obs": rand(size, obs_dim),
        "action": rand(size, 4).clamp(-1, 1),
        "reward": rand(size),
        "next_obs": rand(size, obs_dim),
        "terminal": (torch.rand(size, generator=gen) < 0.05).float(),
        "discount": torch.full((size,), 0.97**3),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--algo", default="ddpg", choices=["ddpg", "td3"])
    parser.add_argument("--blocks", type=int, default=10)
    parser.add_argument("--per-block", type=int, default=200)
    parser.add_argument("--batch", type=int, default=256)
    args = parser.parse_args()
    torch.set_num_threads(1)
    torch.manual_seed(0)
    scale = [1.0] * 3 + [0.5] * 3 + [0.2] * 6 + [33.3] * 3
    eager = ActorCritic(
        15, 4, [128, 128], [128, 128], OffPolicyConfig(), MotionAlgo(args.algo), scale, 1.0
    )
    compiled = ActorCritic(
        15,
        4,
        [128, 128],
        [128, 128],
        OffPolicyConfig(compile=True),
        MotionAlgo(args.algo),
        scale,
        1.0,
    )
    compiled.load_state_dict(copy.deepcopy(eager.state_dict()))
    gen = torch.Generator().manual_seed(1)
    batches = [_batch(gen, args.batch, 15) for _ in range(args.per_block)]
    torch.manual_seed(0)
    start = time.perf_counter()
    compiled.update(batches[0])
    compile_s = time.perf_counter() - start
    torch.manual_seed(0)
    eager.update(batches[0])
    times: dict[str, list[float]] = {"eager": [], "compiled": []}
    for _ in range(args.blocks):
        for name, learner in (("eager", eager), ("compiled", compiled)):
            torch.manual_seed(len(times[name]))  # TD3's smoothing noise: the same draws
            t0 = time.perf_counter()
            for batch in batches:
                learner.update(batch)
            times[name].append((time.perf_counter() - t0) / len(batches) * 1e3)
    gap = max(
        float((a - b).detach().abs().max())
        for a, b in zip(eager.actor.parameters(), compiled.actor.parameters(), strict=True)
    )
    rows = [
        [name, f"{statistics.median(ms):.2f}", f"{min(ms):.2f}", f"{max(ms):.2f}"]
        for name, ms in times.items()
    ]
    print_table(["update", "median ms", "min ms", "max ms"], rows)
    print(
        f"compile (first call) {compile_s:.1f} s; speed-up {statistics.median(times['eager']) / statistics.median(times['compiled']):.2f}x"
    )
    print(
        f"after {1 + args.blocks * args.per_block} identical updates the actors differ by at most {gap:.2e}"
    )


if __name__ == "__main__":
    main()
