"""MLflow models: an ONNX model saved in MLflow's model format (a pyfunc), so that
``mlflow.pyfunc.load_model("runs:/<run id>/<name>")`` serves it once the directory is
one of the run's artifacts."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def save_onnx_pyfunc(
    model: Any, path: Path, input_example: np.ndarray, metadata: dict[str, Any]
) -> Path:
    """Write ``model`` (an ``onnx.ModelProto``) as an MLflow model directory at ``path``,
    with the signature inferred from ``input_example`` and its outputs, the example, and
    ``metadata`` in its MLmodel file. Returns ``path``.

    Raises:
        FileExistsError: ``path`` exists.
    """
    import mlflow.onnx
    import onnxruntime as ort
    from mlflow.models import infer_signature

    session = ort.InferenceSession(model.SerializeToString(), providers=["CPUExecutionProvider"])
    (name,) = [i.name for i in session.get_inputs()]
    output = session.run(None, {name: input_example.astype(np.float32)})[0]
    mlflow.onnx.save_model(
        model,
        str(path),
        signature=infer_signature(input_example.astype(np.float32), output),
        input_example=input_example.astype(np.float32),
        metadata=metadata,
        save_as_external_data=False,
        onnx_execution_providers=["CPUExecutionProvider"],
    )
    return path
