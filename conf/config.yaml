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
  - search: null          # a hyperparameter search (search=hover_ddpg, search=task_dqn; with -m)
  - override hydra/help: htamp
  - override hydra/job_logging: htamp   # stage messages and the closing summary: stdout and htamp.log

stages: [motion, task, mission]
seed: 0
torch_threads: 1
dry_run: false
resume: null            # set by `htamp resume=<run id or run directory>`

hydra:
  searchpath:
    - htamp-scenario://
  # One directory per invocation, also for invocations started in the same second:
  # microseconds plus the process (and scheduler job) id; a sweep's jobs get subdirectories.
  # Absolute, under the directory the command started from, also for jobs that a launcher
  # runs elsewhere (a Ray worker's working directory is Ray's own).
  run:
    dir: ${htamp_cwd:}/outputs/runs/${now:%Y-%m-%d}/${now:%H-%M-%S.%f}-${htamp_job_id:}
  sweep:
    dir: ${htamp_cwd:}/outputs/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S.%f}-${htamp_job_id:}
    subdir: ${hydra.job.num}
  job:
    name: htamp
    chdir: false
  callbacks:
    sweep_run:
      _target_: htamp.tracking.sweep.SweepRunCallback
