# @package _global_
# Hyperparameter search (Hydra's Optuna sweeper, `pip install -e .[search]`): DDPG's learning
# rates and exploration noise on the hover stage, minimising the PyBullet hover error.
#   htamp -m search=hover_ddpg                          # 16 trials, 2 at a time
#   htamp -m search=hover_ddpg hydra.launcher.n_jobs=2 hydra/launcher=joblib
# Each trial is one job run under the sweep run; the sweep run records the best trial
# (tag htamp.best_job, metric objective/best_value) and Optuna's optimization_results.yaml.
defaults:
  - override /hydra/sweeper: optuna
  - override /curriculum: hover_only

stages: [motion]
objective:
  metric: hover/eval/final_error_m
  direction: minimize

hydra:
  sweeper:
    direction: ${objective.direction}
    study_name: hover_ddpg
    n_trials: 16
    n_jobs: 2               # trials proposed (and launched) at once
    sampler:
      seed: ${seed}
    params:
      motion.off_policy.actor_lr: tag(log, interval(1e-4, 3e-3))
      motion.off_policy.critic_lr: tag(log, interval(3e-4, 1e-2))
      motion.off_policy.noise_sigma: interval(0.02, 0.2)
