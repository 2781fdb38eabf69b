"""How noisy APG's actor gradient is, for window lengths side by side: norm, agreement, clipping.

Flies ``motion=apg``'s hover stage (the composed config, ``--robots`` robots) with one fixed
policy, from scratch or a motion checkpoint (``--checkpoint``, a stage's ``.pt``), and for
each window length collects the actor's gradient of ``--windows`` consecutive windows
without stepping the actor or the value (the flights go on from window to window, so the
windows see the stage's mix of fresh and settled robots). Printed per length: the median
gradient norm, the norm of the mean gradient, the signal-to-noise ratio
``|mean|^2 / mean |g - mean|^2`` (the gradient one window gives against its scatter), the
mean cosine between two windows' gradients, the share of windows whose norm exceeds
``motion.apg.max_grad_norm`` (the clip), and the seconds a window costs. One torch thread.

    .venv/bin/python bench/bench_apg_gradient.py
    .venv/bin/python bench/bench_apg_gradient.py --checkpoint RUN_DIR/motion/checkpoints/hover.pt
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch
from bench_apg_window import hover_loop
from bench_motion import default_setup


def gradients(motion, robot, sim, args, horizon: int) -> tuple[list[torch.Tensor], float]:
    """The actor's flattened gradients of ``args.windows`` windows of ``horizon`` steps (after
    ``args.warmup`` windows that only fly), and the seconds a recorded window took."""
    overrides = [f"num_envs={args.robots}", f"apg.horizon={horizon}"]
    loop = hover_loop(motion, robot, sim, overrides, args.seed)
    learner = loop.learner
    if args.checkpoint:
        learner.load_state_dict(torch.load(args.checkpoint, weights_only=False)["learner"])
    params = list(learner.actor.parameters())
    grads: list[torch.Tensor] = []

    def record(loss: torch.Tensor) -> None:
        grads.append(torch.cat([g.flatten() for g in torch.autograd.grad(loss, params)]))

    learner.actor_step = record  # the policy stays fixed: gradients are read, not applied
    learner.value_steps = lambda *_: None
    for _ in range(args.warmup):
        loop.window()
    grads.clear()
    start = time.perf_counter()
    for _ in range(args.windows):
        loop.window()
    return grads, (time.perf_counter() - start) / args.windows


def main() -> None:
    """Parse arguments, collect each length's gradients, print their statistics."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--horizons", type=int, nargs="+", default=[8, 16, 32, 64])
    parser.add_argument("--robots", type=int, default=1024)
    parser.add_argument("--windows", type=int, default=12, help="recorded windows per length")
    parser.add_argument("--warmup", type=int, default=3, help="windows flown before recording")
    parser.add_argument("--checkpoint", default=None, help="a motion stage checkpoint (.pt)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)
    motion, robot, sim, _ = default_setup(["motion=apg"])
    clip = motion.apg.max_grad_norm
    print(f"{args.robots} robots, {args.windows} windows a length, clip at {clip}")
    for horizon in args.horizons:
        grads, seconds = gradients(motion, robot, sim, args, horizon)
        g = torch.stack(grads)
        mean = g.mean(0)
        norms = g.norm(dim=1)
        snr = mean.square().sum() / (g - mean).square().sum(1).mean()
        unit = g / norms.clamp_min(1e-30)[:, None]
        k = len(g)
        cosine = ((unit @ unit.T).sum() - k) / (k * (k - 1))
        clipped = float((norms > clip).float().mean()) if clip > 0 else 0.0
        print(
            f"horizon {horizon:4d}: median norm {statistics.median(norms.tolist()):.3g}, "
            f"norm of the mean {mean.norm():.3g}, SNR {snr:.3g}, mean cosine {cosine:.3f}, "
            f"clipped {clipped:.0%}, {seconds:.2f} s a window",
            flush=True,
        )


if __name__ == "__main__":
    main()
