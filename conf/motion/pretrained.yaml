# The motion policy shipped in the package (htamp/assets/motion_policy.pt, DDPG, made by
# tools/make_pretrained.py): no training; the stage still evaluates, logs and plots it.
# Any other policy: `htamp motion.pretrained=<path.pt | MLflow run id>`.
defaults:
  - ddpg
  - _self_
pretrained: package
