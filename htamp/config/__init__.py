"""Typed configuration: the schema of every config group and the scenario format."""
