"""MLflow tracking: the run layout, params, metrics in batches, artifacts, sweep runs.

The only package of htamp that imports mlflow.
"""

from htamp.tracking.recorder import NullRecorder, Recorder
from htamp.tracking.runs import StoreError, Tracking, open_tracking

__all__ = ["NullRecorder", "Recorder", "StoreError", "Tracking", "open_tracking"]
