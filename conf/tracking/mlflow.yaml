# Record runs in MLflow. Default store: sqlite:///outputs/mlflow.db in the directory the
# command starts from; set `tracking.uri=...` or MLFLOW_TRACKING_URI for another store.
enabled: true
uri: null
artifact_root: null
metric_flush_every: 1000
