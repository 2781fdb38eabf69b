"""Exported motion policies: agreement with torch and the C header's forward time.

For the shipped policy (2 x 128) and a Crazyflie-sized actor of the paper's 2 x 64
(random weights, the same input scaling), one row each: the largest difference from the
torch actor over 1,000 random error states of the ONNX model (onnxruntime), the C header
(compiled with the system compiler, ``-O2``) and the numpy layers, and the microseconds
one C forward call takes (median of 5 runs of 200,000 calls, one core).

    .venv/bin/python bench/bench_export.py
"""

from __future__ import annotations

import statistics

import torch
from table import print_table

from htamp.learn.policy import MotionPolicy, build_actor, load_policy
from htamp.motion import export_check as check
from htamp.motion.export import c_header, onnx_model, policy_layers
from htamp.motion.pretrained import PACKAGED_POLICY


def main() -> None:
    torch.manual_seed(0)
    shipped = load_policy(PACKAGED_POLICY)
    small = MotionPolicy.from_actor(
        build_actor(
            shipped.spec["obs_dim"],  # the shipped policy's inputs
            4,
            [64, 64],
            shipped.spec["obs_scale"],
            shipped.spec["obs_clip"],
        ),
        "ddpg",
    )
    rows = []
    for name, policy in (("shipped, 2 x 128", shipped), ("Crazyflie-sized, 2 x 64", small)):
        layers = policy_layers(policy)
        x = check.random_error_states(1000, layers.inputs)
        with torch.no_grad():
            expected = policy.actor(torch.from_numpy(x)).numpy()
        header = c_header(layers, [name])
        runs = [check.c_outputs(header, x) for _ in range(5)]
        rows.append(
            [
                name,
                f"{check.max_error(check.onnx_outputs(onnx_model(layers), x), expected):.2e}",
                f"{check.max_error(runs[0][0], expected):.2e}",
                f"{check.max_error(layers.forward(x), expected):.2e}",
                f"{statistics.median(us for _, us in runs):.1f}",
            ]
        )
    print_table(
        ["policy", "ONNX max error", "C max error", "numpy max error", "C forward (us)"], rows
    )


if __name__ == "__main__":
    main()
