# SLURM through submitit (hydra-submitit-launcher, `pip install -e .[cluster]`): every job
# of the sweep becomes one task of a SLURM job array, submitted from the login node, which
# waits for them and then finishes the sweep run. Jobs must reach the tracking store: use a
# server (`tracking.uri=http://HOST:5000`, see `make mlflow-server`), not the local SQLite file.
#   htamp -m hydra/launcher=submitit_slurm hydra.launcher.partition=cpu seed=0,1,2,3,4 \
#     stages=[motion] tracking.uri=http://login1:5000
_target_: hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
timeout_min: 120
cpus_per_task: 2          # one for torch, one for PyBullet's evaluation and the tracking client
gpus_per_node: null
tasks_per_node: 1
mem_gb: 4
nodes: 1
name: ${hydra.job.name}
stderr_to_stdout: false
partition: null           # your cluster's partition, e.g. hydra.launcher.partition=cpu
qos: null
comment: null
constraint: null
exclude: null
gres: null
cpus_per_gpu: null
gpus_per_task: null
mem_per_gpu: null
mem_per_cpu: null
account: null
signal_delay_s: 120       # SIGUSR1 this long before the time limit
max_num_timeout: 0        # requeues after a time-out (htamp runs do not resume yet)
additional_parameters: {}
array_parallelism: 256    # jobs of the array running at once
setup: null               # shell lines run before the job, e.g. ["source ~/htamp/.venv/bin/activate"]
