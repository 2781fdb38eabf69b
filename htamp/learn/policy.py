"""A trained motion policy as a file: the actor, its input scaling, its provenance.

File format (``torch.save`` of a dict, loaded with ``weights_only=True``)::

    {"format": "htamp.motion_policy/1",
     "algo": "ddpg" | "td3" | "ppo" | "sac" | "apg",
     "obs_dim": 12, "action_dim": 4, "hidden": [64, 64],
     "obs_scale": [12 floats], "obs_clip": float,
     "output": "tanh" | "clip",          # tanh actor (DDPG/TD3, SAC's squashed mean) or clipped Gaussian mean (PPO)
     "actor": state_dict of the nn.Sequential,
     "stages": {name: state_dict},       # optional: the actor after each curriculum stage
     "meta": {...}}                      # plain data: config, metrics, curves, ...

The actor maps the raw 12-D error state of paper eq. (5) (what the default motion env
observes) to four normalised rotor speeds in [-1, 1]; the scaling is inside it.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from htamp import atomic
from htamp.config.motion_env import INPUT_FIELDS, ObservationConfig
from htamp.learn.networks import InputScaling, scaled_mlp

FORMAT = "htamp.motion_policy/1"
"""Value of the ``format`` key of a policy file."""


class Clip(nn.Module):
    """Clamp to [-1, 1] (the head of a policy without tanh, e.g. PPO's Gaussian mean)."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Elementwise clamp."""
        return x.clamp(-1.0, 1.0)


def build_actor(
    obs_dim: int,
    action_dim: int,
    hidden: list[int],
    obs_scale: list[float] | None,
    obs_clip: float,
    output: str = "tanh",
) -> nn.Sequential:
    """The actor architecture a policy file describes."""
    head: nn.Module = nn.Tanh() if output == "tanh" else Clip()
    scaling = InputScaling(obs_scale, obs_clip) if obs_scale is not None else None
    return scaled_mlp(scaling, obs_dim, hidden, action_dim, head)


class MotionPolicy:
    """A deterministic motion policy: raw error state -> rotor commands."""

    def __init__(
        self,
        actor: nn.Module,
        spec: dict[str, Any],
        stages: dict[str, dict[str, torch.Tensor]] | None = None,
    ) -> None:
        """Wrap ``actor`` (eval mode, no gradients); ``spec`` is the file's header."""
        self.actor = actor.eval().requires_grad_(False)
        """The network, input scaling included."""
        self.spec = spec
        """Architecture and provenance (the file's keys except ``actor`` and ``stages``)."""
        self.stages = dict(stages or {})
        """Curriculum stage name -> the actor's weights at the end of that stage."""

    def stage(self, name: str) -> MotionPolicy:
        """The policy as it was at the end of curriculum stage ``name``.

        Raises:
            KeyError: the file holds no such stage.
        """
        if name not in self.stages:
            raise KeyError(
                f"this motion policy holds no curriculum stage {name!r} "
                f"(stages: {', '.join(self.stages) or 'none'})"
            )
        actor = build_actor(
            self.spec["obs_dim"],
            self.spec["action_dim"],
            self.spec["hidden"],
            self.spec["obs_scale"],
            self.spec["obs_clip"],
            self.spec.get("output", "tanh"),
        )
        actor.load_state_dict(self.stages[name])
        return MotionPolicy(actor, {**self.spec, "meta": {**self.meta, "stage": name}})

    def with_stages(self, policies: dict[str, MotionPolicy]) -> MotionPolicy:
        """This policy carrying the weights of ``policies`` as its curriculum stages."""
        stages = {
            name: {k: v.clone() for k, v in pol.actor.state_dict().items()}
            for name, pol in policies.items()
        }
        return MotionPolicy(self.actor, self.spec, {**self.stages, **stages})

    @property
    def observation(self) -> ObservationConfig:
        """The error state this policy was trained on: its motion env's observation
        settings where the file records them, else what its input layer implies."""
        trained = self.meta.get("config", {}).get("motion", {}).get("env", {}).get("observation")
        known = {f.name for f in dataclasses.fields(ObservationConfig)}
        kept = {k: v for k, v in (trained or {}).items() if k in known - INPUT_FIELDS}
        spec = self.spec
        return ObservationConfig.of_inputs(spec["obs_dim"], spec.get("obs_scale"), **kept)

    @property
    def meta(self) -> dict[str, Any]:
        """Provenance: config, metrics, stage (whatever the producer recorded)."""
        return self.spec.get("meta", {})

    def __call__(self, obs: torch.Tensor | np.ndarray) -> torch.Tensor | np.ndarray:
        """(N, 12) error states -> (N, 4) actions, as a tensor or as a float64 array."""
        with torch.no_grad():
            if isinstance(obs, np.ndarray):
                return self.actor(torch.from_numpy(obs).float()).double().numpy()
            return self.actor(obs.float()).to(obs.dtype)

    @classmethod
    def from_actor(
        cls, actor: nn.Sequential, algo: str, meta: dict[str, Any] | None = None
    ) -> MotionPolicy:
        """A policy around a copy of a live actor (e.g. the learner's, mid-curriculum), an
        ``nn.Sequential`` as :func:`build_actor` makes it: its sizes, input scaling and
        head are read off the modules."""
        linears = [m for m in actor if isinstance(m, nn.Linear)]
        scaling = actor[0] if isinstance(actor[0], InputScaling) else None
        spec: dict[str, Any] = {
            "format": FORMAT,
            "algo": algo,
            "obs_dim": linears[0].in_features,
            "action_dim": linears[-1].out_features,
            "hidden": [m.out_features for m in linears[:-1]],
            "obs_scale": scaling.factors if scaling is not None else None,
            "obs_clip": scaling.clip if scaling is not None else 0.0,
            "output": "clip" if isinstance(actor[-1], Clip) else "tanh",
            "meta": meta or {},
        }
        copy = build_actor(
            spec["obs_dim"],
            spec["action_dim"],
            spec["hidden"],
            spec["obs_scale"],
            spec["obs_clip"],
            spec["output"],
        )
        copy.load_state_dict(actor.state_dict())
        return cls(copy, spec)

    def save(self, path: Path | str) -> Path:
        """Write the policy file; returns its path."""
        return atomic.torch_save(self.to_data(), path)

    def to_data(self) -> dict[str, Any]:
        """The policy as the plain dict a policy file holds (tensors, numbers, strings)."""
        return {**self.spec, "actor": self.actor.state_dict(), "stages": self.stages}


#: Widest hidden layer and deepest network a policy file may declare (the shipped one: 2 x 128).
MAX_UNITS, MAX_LAYERS = 4096, 8


def _check_architecture(path: Path | str, spec: dict[str, Any], weights: list[Any]) -> None:
    """Refuse a declared architecture beyond the caps, or tensors that do not match it,
    before anything is allocated for it."""
    dims = [spec.get("obs_dim"), *(spec.get("hidden") or []), spec.get("action_dim")]
    if (
        not all(
            isinstance(d, int) and not isinstance(d, bool) and 1 <= d <= MAX_UNITS for d in dims
        )
        or not 1 <= len(dims) - 2 <= MAX_LAYERS
    ):
        raise ValueError(
            f"{path}: declares layers {dims}; a motion policy has 1..{MAX_LAYERS} hidden layers "
            f"of 1..{MAX_UNITS} units"
        )
    want = [shape for a, b in zip(dims[:-1], dims[1:], strict=True) for shape in ((b, a), (b,))]
    for state in weights:
        got = (
            [tuple(t.shape) for k, t in state.items() if k.endswith((".weight", ".bias"))]
            if isinstance(state, dict)
            else None
        )
        if got != want:
            raise ValueError(
                f"{path}: its weights do not match the architecture it declares "
                f"(layers {dims}): the file is damaged or was edited"
            )


def _check_values(path: Path | str, spec: dict[str, Any], weights: dict[str, dict]) -> None:
    """Refuse a policy that is well-formed but cannot fly: an output head that does not
    keep the actions in [-1, 1], an input scale that is zero or not finite (that input
    would be ignored or poison every action), a negative clip, non-finite weights."""
    output = spec.get("output", "tanh")
    if output not in ("tanh", "clip"):
        raise ValueError(
            f"{path}: output {output!r}: a motion policy's actions are squashed by 'tanh' or "
            "'clip' into the rotor range [-1, 1]"
        )
    scale, clip = spec.get("obs_scale"), spec.get("obs_clip", 0.0)
    if scale is not None:
        values = list(scale) if isinstance(scale, list | tuple) else [scale]
        bad = [
            v for v in values if not isinstance(v, int | float) or not math.isfinite(v) or v == 0
        ]
        if len(values) != spec["obs_dim"] or bad:
            raise ValueError(
                f"{path}: obs_scale needs {spec['obs_dim']} finite non-zero factors, one per "
                f"input, got {len(values)} with {bad[:3]}"
            )
    if not isinstance(clip, int | float) or not math.isfinite(clip) or clip < 0:
        raise ValueError(f"{path}: obs_clip must be a finite number >= 0, got {clip!r}")
    for where, state in weights.items():
        for key, tensor in state.items():
            if not torch.is_tensor(tensor) or not torch.isfinite(tensor).all():
                raise ValueError(
                    f"{path}: {where} tensor '{key}' holds values that are not finite "
                    "numbers: the policy cannot fly"
                )
        buffer = state.get("0.scale")  # what the actor's input scaling loads
        if scale is not None and buffer is not None:
            declared = torch.as_tensor(values, dtype=torch.float32)
            if buffer.shape != declared.shape or not torch.equal(buffer.float(), declared):
                raise ValueError(
                    f"{path}: {where} tensor '0.scale' is not the obs_scale the file declares "
                    "(the input scaling would differ from the one checked): damaged or edited"
                )


def load_policy(path: Path | str) -> MotionPolicy:
    """Read a policy file written by :meth:`MotionPolicy.save`.

    Raises:
        FileNotFoundError: no such file.
        ValueError: the file is not an htamp motion policy.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"motion policy file {path} does not exist")
    try:
        data = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises several types for a non-checkpoint file
        raise ValueError(f"{path} is not a readable motion policy file: {err}") from err
    return policy_from_data(data, path)


def policy_from_data(data: Any, source: Path | str) -> MotionPolicy:
    """The policy of :meth:`MotionPolicy.to_data`'s dict (read from ``source``, named in errors).

    Raises:
        ValueError: ``data`` is not an htamp motion policy, or its architecture is refused.
    """
    path = source
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ValueError(f"{path} is not an htamp motion policy (expected format {FORMAT!r})")
    spec = {k: v for k, v in data.items() if k not in ("actor", "stages")}
    stages = data.get("stages") or {}
    weights = [data.get("actor"), *stages.values()]
    _check_architecture(path, spec, weights)
    named = {"actor": data["actor"], **{f"stage {s!r}": w for s, w in stages.items()}}
    _check_values(path, spec, named)
    actor = build_actor(
        spec["obs_dim"],
        spec["action_dim"],
        spec["hidden"],
        spec["obs_scale"],
        spec["obs_clip"],
        spec.get("output", "tanh"),
    )
    actor.load_state_dict(data["actor"])
    return MotionPolicy(actor, spec, data.get("stages"))
