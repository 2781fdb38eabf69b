# htamp: the default pipeline (motion -> task -> mission) on paper setting A.
# Each entry picks one file of a config group; override any of them on the command line,
# e.g. `htamp scenario=paper_setting_b motion.algo=td3 seed=3`.
defaults:
  - htamp_schema          # the typed schema (htamp/config/schema.py)
  - robot: cf2x
  - motion: ddpg
  - curriculum: hover_track
  - task: dqn
  - uncertainty: measured   # estimated by flying the motion policy in PyBullet (none, fixed: the model without it)
  - mission: default
  - tracking: mlflow
  - preset: quick
  - scenario: paper_setting_a   # a name under scenarios/ or a path to a .yaml file
  - _self_
  - override hydra/help: htamp

stages: [motion, task, mission]
seed: 0
torch_threads: 1
dry_run: false

hydra:
  searchpath:
    - htamp-scenario://
  run:
    dir: outputs/runs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    name: htamp
    chdir: false
  callbacks:
    sweep_run:
      _target_: htamp.tracking.sweep.SweepRunCallback
