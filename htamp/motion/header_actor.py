"""The exported C header flown: ``policy.h`` compiled by the system C compiler into a
shared library and called through ctypes, as an actor the evaluations and missions fly
like the torch one (``mission.controller=policy_h``; the export stage's flights).

The library holds one function around the header's ``htamp_policy_forward``: a batch of
N error states (float32, row-major) in, N rotor commands out. Nothing of torch runs in
the forward pass, so what flies is exactly what a microcontroller would compute (in
float32, with the C library's ``tanhf``).
"""

from __future__ import annotations

import ctypes
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import torch
from torch import nn

from htamp.learn.policy import MotionPolicy
from htamp.motion.export import PREFIX, c_header, policy_layers
from htamp.motion.export_check import compiler

_BATCH = f"""#include "policy.h"

void {PREFIX}_batch(const float *in, float *out, int n)
{{
    int k;
    for (k = 0; k < n; ++k)
        {PREFIX}_forward(in + k * {PREFIX.upper()}_INPUTS, out + k * {PREFIX.upper()}_OUTPUTS);
}}
"""


class HeaderActor(nn.Module):
    """A C header's forward function as a (frozen) torch module: (N, D) -> (N, R)."""

    def __init__(self, header: str, inputs: int, outputs: int) -> None:
        """Compile ``header`` (``-std=c99 -O2 -shared -fPIC``) of a policy with ``inputs``
        and ``outputs`` numbers, and load it.

        Raises:
            RuntimeError: no C compiler, or it rejects the header.
        """
        super().__init__()
        cc = compiler()
        if cc is None:
            raise RuntimeError("no C compiler (cc, gcc or clang) to build policy.h with")
        self._dir = tempfile.TemporaryDirectory(prefix="htamp-policy-h-")
        where = Path(self._dir.name)
        (where / "policy.h").write_text(header)
        (where / "batch.c").write_text(_BATCH)
        library = where / "libpolicy.so"
        build = subprocess.run(
            [cc, "-std=c99", "-O2", "-shared", "-fPIC", "-o", str(library), str(where / "batch.c")]
            + ["-lm"],
            capture_output=True,
            text=True,
        )
        if build.returncode != 0:
            raise RuntimeError(f"policy.h does not compile: {build.stderr.strip()}")
        self._lib = ctypes.CDLL(str(library))
        self._batch = getattr(self._lib, f"{PREFIX}_batch")
        pointer = np.ctypeslib.ndpointer(dtype=np.float32, flags="C_CONTIGUOUS")
        self._batch.argtypes = [pointer, pointer, ctypes.c_int]
        self._batch.restype = None
        self.inputs, self.outputs = inputs, outputs

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Rotor commands for the error states ``x`` (computed in C, float32)."""
        states = np.ascontiguousarray(x.detach().cpu().numpy(), dtype=np.float32)
        if states.ndim != 2 or states.shape[1] != self.inputs:
            raise ValueError(f"policy.h takes (N, {self.inputs}) states, got {states.shape}")
        out = np.empty((len(states), self.outputs), dtype=np.float32)
        self._batch(states, out, len(states))
        return torch.from_numpy(out)


def header_policy(policy: MotionPolicy, header: str | None = None) -> MotionPolicy:
    """``policy`` flown through its C header (``header``, or the one the export writes):
    the same file spec (observation, algorithm, meta), the actor compiled C."""
    text = header if header is not None else c_header(policy_layers(policy), ["htamp policy"])
    spec = {**policy.spec, "meta": {**policy.meta, "flown_as": "policy.h"}}
    actor = HeaderActor(text, int(policy.spec["obs_dim"]), int(policy.spec["action_dim"]))
    return MotionPolicy(actor, spec)
