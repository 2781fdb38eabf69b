"""One DDPG/TD3 update computed each way ``motion.off_policy.update`` offers (``fused``: by
hand, ``eager``: autograd, ``compiled``: autograd through ``torch.compile``), side by side
in one process: the default curriculum's networks (2 x 128, 15 inputs) at batch 256, one
torch thread. Blocks of updates alternate between the learners (the same weights and
batches), so a shared machine's load falls on all alike; a compile's time is reported
apart, and the learners' weights after the same updates are compared with eager's.

    .venv/bin/python bench/bench_update.py
    .venv/bin/python bench/bench_update.py --kinds eager fused compiled --algo td3
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch
from table import print_table

from htamp.config.motion import MotionAlgo
from htamp.config.off_policy import OffPolicyConfig, UpdateKind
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


def _gap(reference: ActorCritic, other: ActorCritic) -> float:
    pairs = zip(reference.actor.parameters(), other.actor.parameters(), strict=True)
    return max(float((a - b).detach().abs().max()) for a, b in pairs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--algo", default="ddpg", choices=["ddpg", "td3"])
    parser.add_argument(
        "--kinds", nargs="+", default=["eager", "fused"], choices=[k.value for k in UpdateKind]
    )
    parser.add_argument("--blocks", type=int, default=10)
    parser.add_argument("--per-block", type=int, default=200)
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--threads", type=int, default=1, help="torch intra-op threads")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    scale = [1.0] * 3 + [0.5] * 3 + [0.2] * 6 + [33.3] * 3
    kinds = ["eager", *[k for k in args.kinds if k != "eager"]]  # eager: the reference

    def make(kind: str) -> ActorCritic:
        cfg = OffPolicyConfig(update=UpdateKind(kind))
        torch.manual_seed(0)
        return ActorCritic(15, 4, [128, 128], [128, 128], cfg, MotionAlgo(args.algo), scale, 1.0)

    learners = {kind: make(kind) for kind in kinds}  # the same seed: the same weights
    gen = torch.Generator().manual_seed(1)
    batches = [_batch(gen, args.batch, 15) for _ in range(args.per_block)]
    first_s = {}
    for kind, learner in learners.items():
        torch.manual_seed(0)
        t0 = time.perf_counter()
        learner.update(batches[0])  # a compile happens here
        first_s[kind] = time.perf_counter() - t0
    times: dict[str, list[float]] = {kind: [] for kind in kinds}
    gaps: dict[str, float] = {}
    for block in range(args.blocks):
        for kind, learner in learners.items():
            torch.manual_seed(block)  # TD3's smoothing noise: the same draws
            t0 = time.perf_counter()
            for batch in batches:
                learner.update(batch)
            times[kind].append((time.perf_counter() - t0) / len(batches) * 1e3)
        if block == 0:  # later, training on the same batches again amplifies round-off
            gaps = {kind: _gap(learners["eager"], learner) for kind, learner in learners.items()}
    eager_ms = statistics.median(times["eager"])
    rows = []
    for kind, ms in times.items():
        rows.append(
            [
                kind,
                f"{statistics.median(ms):.2f}",
                f"{min(ms):.2f}",
                f"{max(ms):.2f}",
                f"{eager_ms / statistics.median(ms):.2f}x",
                f"{first_s[kind]:.2f}",
                f"{gaps[kind]:.1e}",
            ]
        )
    print_table(
        ["update", "median ms", "min ms", "max ms", "vs eager", "first s", "actor gap"], rows
    )
    print(
        f"{args.algo}, {1 + args.blocks * args.per_block} identical updates each; actor gap: "
        f"the largest difference of an actor weight from eager's after {1 + args.per_block}"
    )


if __name__ == "__main__":
    main()
