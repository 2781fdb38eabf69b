"""The pipeline: stages run in order, each in its own MLflow run under the invocation's."""
