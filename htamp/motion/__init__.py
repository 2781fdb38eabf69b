"""Motion learning end to end: training environments, curriculum, evaluation, the pipeline stage."""
