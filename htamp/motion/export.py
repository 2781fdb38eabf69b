"""A motion policy out of the framework: ONNX, a dependency-free C header, plain layers.

Both formats are written from one reading of the actor (:func:`policy_layers`): the
fixed input scaling (``x * scale``, clipped to ``+-clip``), the linear layers with ReLU
between them, and the head (``tanh``, or a clip to [-1, 1]). Input: the raw error state
of paper eq. (5) (12 numbers), target minus robot, world frame, in m, rad, m/s and
rad/s, then the error integral (3, m s) and the previous step's actions (4) where the
policy observes them (:meth:`ObservationConfig.of_inputs`). Output: four normalised rotor commands in
[-1, 1]; rotor speed = hover_rpm * (1 + action_range * action) (docs/architecture.md
section 4), the robot's constants being recorded beside the weights.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from torch import nn

from htamp.learn.networks import InputScaling
from htamp.learn.policy import Clip, MotionPolicy

#: The ONNX opset written (Clip with min/max inputs, Gemm, Relu, Tanh).
OPSET = 17
#: Names of the ONNX graph's input and output, and the C header's symbol prefix.
INPUT, OUTPUT, PREFIX = "error_state", "rotor_commands", "htamp_policy"


@dataclass(frozen=True)
class PolicyLayers:
    """The actor as plain arrays, in the order they apply."""

    scale: np.ndarray | None
    """(D,) input factors (None: no scaling)."""
    clip: float
    """Scaled inputs are clipped to +-this (0: no clip)."""
    weights: list[np.ndarray]
    """(out, in) float32 weights of each linear layer; ReLU after all but the last."""
    biases: list[np.ndarray]
    """(out,) float32 biases."""
    head: str
    """``tanh`` or ``clip`` (to [-1, 1])."""

    @property
    def inputs(self) -> int:
        """Input size D."""
        return int(self.weights[0].shape[1])

    @property
    def outputs(self) -> int:
        """Output size (rotors)."""
        return int(self.weights[-1].shape[0])

    def forward(self, x: np.ndarray) -> np.ndarray:
        """(N, D) -> (N, outputs), in float32 as the exported models compute it."""
        h = np.asarray(x, dtype=np.float32)
        if self.scale is not None:
            h = h * self.scale
        if self.clip > 0:
            h = np.clip(h, -self.clip, self.clip)
        for k, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            h = h @ w.T + b
            if k < len(self.weights) - 1:
                h = np.maximum(h, 0.0)
        return np.tanh(h) if self.head == "tanh" else np.clip(h, -1.0, 1.0)


def policy_layers(policy: MotionPolicy) -> PolicyLayers:
    """Read ``policy``'s actor (input scaling, Linear/ReLU stack, tanh or clip head).

    Raises:
        ValueError: an actor of another shape (nothing else is exported).
    """
    scale, clip, weights, biases, head = None, 0.0, [], [], None
    for m in (m for m in policy.actor.modules() if not list(m.children())):
        if isinstance(m, InputScaling):
            scale, clip = m.scale.detach().numpy().astype(np.float32), float(m.clip)
        elif isinstance(m, nn.Linear):
            weights.append(m.weight.detach().numpy().astype(np.float32))
            biases.append(m.bias.detach().numpy().astype(np.float32))
        elif isinstance(m, nn.Tanh):
            head = "tanh"
        elif isinstance(m, Clip):
            head = "clip"
        elif not isinstance(m, nn.ReLU):
            raise ValueError(f"cannot export a motion policy with a {type(m).__name__} layer")
    if not weights or head is None:
        raise ValueError("a motion policy to export needs linear layers and a tanh or clip head")
    return PolicyLayers(scale, clip, weights, biases, head)


def onnx_model(layers: PolicyLayers, metadata: dict[str, str] | None = None):
    """The ONNX model of ``layers``: input ``error_state`` (batch, D), output
    ``rotor_commands`` (batch, 4); ``metadata`` goes into its metadata_props."""
    import onnx
    from onnx import TensorProto, helper, numpy_helper

    init, nodes = [], []
    h = INPUT

    def const(name: str, value: np.ndarray) -> str:
        init.append(numpy_helper.from_array(np.asarray(value, dtype=np.float32), name))
        return name

    if layers.scale is not None:
        nodes.append(helper.make_node("Mul", [h, const("scale", layers.scale)], ["scaled"]))
        h = "scaled"
    if layers.clip > 0:
        low, high = (
            const("clip_low", np.float32(-layers.clip)),
            const("clip_high", np.float32(layers.clip)),
        )
        nodes.append(helper.make_node("Clip", [h, low, high], ["clipped"]))
        h = "clipped"
    for k, (w, b) in enumerate(zip(layers.weights, layers.biases, strict=True)):
        out = f"linear{k}"
        nodes.append(
            helper.make_node("Gemm", [h, const(f"w{k}", w), const(f"b{k}", b)], [out], transB=1)
        )
        h = out
        if k < len(layers.weights) - 1:
            nodes.append(helper.make_node("Relu", [h], [f"relu{k}"]))
            h = f"relu{k}"
    if layers.head == "tanh":
        nodes.append(helper.make_node("Tanh", [h], [OUTPUT]))
    else:
        ones = const("one", np.float32(1.0)), const("minus_one", np.float32(-1.0))
        nodes.append(helper.make_node("Clip", [h, ones[1], ones[0]], [OUTPUT]))
    graph = helper.make_graph(
        nodes,
        "htamp_motion_policy",
        [helper.make_tensor_value_info(INPUT, TensorProto.FLOAT, ["batch", layers.inputs])],
        [helper.make_tensor_value_info(OUTPUT, TensorProto.FLOAT, ["batch", layers.outputs])],
        init,
    )
    model = helper.make_model(
        graph, opset_imports=[helper.make_opsetid("", OPSET)], producer_name="htamp"
    )
    model.ir_version = 8  # readable by onnxruntime releases of the last years
    helper.set_model_props(model, dict(metadata or {}))
    onnx.checker.check_model(model)
    return model


def _c_float(value: float) -> str:
    """A C float literal that round-trips a float32 (``1.0f``, ``0.200000003f``, ``1e-05f``)."""
    text = f"{float(value):.9g}"
    return f"{text}f" if any(c in text for c in ".e") else f"{text}.0f"


def _c_array(name: str, values: np.ndarray) -> str:
    flat = ", ".join(_c_float(float(v)) for v in np.asarray(values, dtype=np.float32).ravel())
    return f"static const float {name}[{values.size}] = {{{flat}}};"


def c_header(layers: PolicyLayers, notes: list[str]) -> str:
    """A C99 header with the weights and ``htamp_policy_forward(const float *in, float *out)``.

    Needs nothing but ``<math.h>`` (``tanhf``); no allocation, a stack buffer of the widest
    layer. ``notes`` become its leading comment (units, scaling, action mapping).
    """
    widest = max(w.shape[0] for w in layers.weights)
    guard = f"{PREFIX.upper()}_H"
    lines = ["/*", *(f" * {n}" if n else " *" for n in notes), " */"]
    lines += [f"#ifndef {guard}", f"#define {guard}", "", "#include <math.h>", ""]
    lines += [
        f"#define {PREFIX.upper()}_INPUTS {layers.inputs}",
        f"#define {PREFIX.upper()}_OUTPUTS {layers.outputs}",
        "",
    ]
    if layers.scale is not None:
        lines.append(_c_array(f"{PREFIX}_scale", layers.scale))
    for k, (w, b) in enumerate(zip(layers.weights, layers.biases, strict=True)):
        lines += [_c_array(f"{PREFIX}_w{k}", w), _c_array(f"{PREFIX}_b{k}", b)]
    body = [
        "",
        f"/* in: {PREFIX.upper()}_INPUTS floats (the raw error state); out: {PREFIX.upper()}_OUTPUTS in [-1, 1]. */",
        f"static inline void {PREFIX}_forward(const float *in, float *out)",
        "{",
        f"    float a[{widest}], b[{max(widest, layers.inputs)}];",
        "    int i, j;",
        f"    for (i = 0; i < {layers.inputs}; ++i) {{",
        "        float x = in[i]"
        + (f" * {PREFIX}_scale[i]" if layers.scale is not None else "")
        + ";",
    ]
    if layers.clip > 0:
        c = _c_float(layers.clip)
        body.append(f"        x = x > {c} ? {c} : (x < -{c} ? -{c} : x);")
    body += ["        b[i] = x;", "    }"]
    src, dst = "b", "a"
    for k, w in enumerate(layers.weights):
        n_out, n_in = w.shape
        last = k == len(layers.weights) - 1
        target = "out" if last else dst
        body += [
            f"    for (i = 0; i < {n_out}; ++i) {{",
            f"        float s = {PREFIX}_b{k}[i];",
            f"        for (j = 0; j < {n_in}; ++j) s += {PREFIX}_w{k}[i * {n_in} + j] * {src}[j];",
        ]
        if not last:
            body.append(f"        {target}[i] = s > 0.0f ? s : 0.0f;")
        elif layers.head == "tanh":
            body.append(f"        {target}[i] = tanhf(s);")
        else:
            body.append(f"        {target}[i] = s > 1.0f ? 1.0f : (s < -1.0f ? -1.0f : s);")
        body.append("    }")
        src, dst = dst, src
    body += ["}", "", f"#endif /* {guard} */", ""]
    return "\n".join(lines + body)
