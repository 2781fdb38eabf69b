# htamp --help
app_name: htamp
header: |
  htamp: hierarchical task and motion planning with deep reinforcement learning.

  A DDPG motion policy learns to fly a quadrotor (hover, then track a 4 m/s circle);
  a DQN task policy learns which robot moves, picks, drops or waits; the mission
  flies the team through the learned policies in a PyBullet warehouse.
  Every run is recorded in MLflow (default: sqlite:///outputs/mlflow.db).
footer: |
  Examples:
    htamp                                         # default pipeline on paper_setting_a
    htamp scenario=paper_setting_b seed=3          # a shipped scenario by name
    htamp scenario=../warehouses/dock3.yaml        # any scenario file
    htamp scenario.goals.red=table_1               # override a scenario key
    htamp stages=[task] uncertainty=fixed          # run some stages only
    htamp stages=[export] motion=pretrained        # the policy as ONNX, C header, MLflow model
    htamp dry_run=true                             # validate and print the plan
    htamp -m scenario=paper_setting_a,paper_setting_b uncertainty=none,fixed
    mlflow ui --backend-store-uri sqlite:///outputs/mlflow.db   # every run ends saying where to look

  Powered by Hydra (https://hydra.cc)
  Use --hydra-help to view Hydra specific help
template: |
  ${hydra.help.header}

  == Configuration groups ==
  Compose your configuration from those groups (group=option)

  $APP_CONFIG_GROUPS
  scenario: ${htamp_scenarios:} (or the path of any scenario .yaml file)

  == Config ==
  Override anything in the config (foo.bar=value)

  $CONFIG

  ${hydra.help.footer}
