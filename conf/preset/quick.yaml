# @package _global_
# Budgets that finish in minutes on a 2-core laptop.
preset:
  name: quick
