"""Statistics shared by the layers: binomial rates with Wilson intervals, seed summaries."""
