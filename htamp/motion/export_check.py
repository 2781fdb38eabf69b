"""Exported policies checked against the torch actor: ONNX through onnxruntime, the C
header compiled by the system C compiler, the MLflow model through ``mlflow.pyfunc``."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from htamp.motion.export import INPUT, PREFIX

#: Largest disagreement with the torch actor an export may show.
TOLERANCE = 1e-5

_HARNESS = """#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "policy.h"

/* argv: inputs file (n x D float32), outputs file, n, timing calls */
int main(int argc, char **argv)
{
    int n = atoi(argv[3]), calls = atoi(argv[4]), k;
    float *in = malloc(sizeof(float) * n * PREFIX_INPUTS), *out = malloc(sizeof(float) * n * PREFIX_OUTPUTS);
    FILE *f = fopen(argv[1], "rb");
    struct timespec t0, t1;
    volatile float sink = 0.0f;
    if (!f || fread(in, sizeof(float), (size_t)n * PREFIX_INPUTS, f) != (size_t)n * PREFIX_INPUTS) return 1;
    fclose(f);
    for (k = 0; k < n; ++k) prefix_forward(in + k * PREFIX_INPUTS, out + k * PREFIX_OUTPUTS);
    f = fopen(argv[2], "wb");
    fwrite(out, sizeof(float), (size_t)n * PREFIX_OUTPUTS, f);
    fclose(f);
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (k = 0; k < calls; ++k) {
        prefix_forward(in + (k % n) * PREFIX_INPUTS, out);
        sink += out[0];
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    printf("%.6f\\n", ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / 1e3 / calls);
    return 0;
}
""".replace("PREFIX_", f"{PREFIX.upper()}_").replace("prefix_", f"{PREFIX}_")


def random_error_states(n: int, dim: int, seed: int = 0) -> np.ndarray:
    """(n, dim) float32 error states: normal, 0.5 m / rad / m/s / rad/s spread, so that
    both the linear range and the input clip are exercised."""
    return (np.random.default_rng(seed).normal(0.0, 0.5, (n, dim))).astype(np.float32)


def onnx_outputs(model: Any, x: np.ndarray) -> np.ndarray:
    """``model`` (an ``onnx.ModelProto``) run by onnxruntime on ``x``."""
    import onnxruntime as ort

    session = ort.InferenceSession(model.SerializeToString(), providers=["CPUExecutionProvider"])
    return session.run(None, {INPUT: x})[0]


def compiler() -> str | None:
    """The system C compiler (``cc``, ``gcc`` or ``clang``), or None."""
    return next((c for c in map(shutil.which, ("cc", "gcc", "clang")) if c), None)


def c_outputs(header: str, x: np.ndarray, calls: int = 200_000) -> tuple[np.ndarray, float]:
    """Compile ``header`` with a harness (``-std=c99 -O2 -Wall -Werror``), run it on
    ``x``; returns its outputs and the microseconds one forward call takes.

    Raises:
        RuntimeError: no C compiler, or it rejects the header.
    """
    cc = compiler()
    if cc is None:
        raise RuntimeError("no C compiler (cc, gcc or clang) to check the header with")
    with tempfile.TemporaryDirectory(prefix="htamp-export-") as tmp:
        d = Path(tmp)
        (d / "policy.h").write_text(header)
        (d / "main.c").write_text(_HARNESS)
        build = subprocess.run(
            [
                cc,
                "-std=c99",
                "-O2",
                "-Wall",
                "-Werror",
                "-o",
                str(d / "run"),
                str(d / "main.c"),
                "-lm",
            ],
            capture_output=True,
            text=True,
        )
        if build.returncode != 0:
            raise RuntimeError(f"the C header does not compile: {build.stderr.strip()}")
        x.astype(np.float32).tofile(d / "in.bin")
        run = subprocess.run(
            [str(d / "run"), str(d / "in.bin"), str(d / "out.bin"), str(len(x)), str(calls)],
            capture_output=True,
            text=True,
            check=True,
        )
        out = np.fromfile(d / "out.bin", dtype=np.float32).reshape(len(x), -1)
        return out, float(run.stdout.strip())


def max_error(a: np.ndarray, b: np.ndarray) -> float:
    """Largest absolute difference."""
    return float(np.max(np.abs(np.asarray(a, np.float64) - np.asarray(b, np.float64))))
