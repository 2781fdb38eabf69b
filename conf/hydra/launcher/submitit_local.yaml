# submitit's local executor (hydra-submitit-launcher, `pip install -e .[cluster]`): the
# SLURM launcher's code path on one machine, jobs in their own processes.
# `htamp -m hydra/launcher=submitit_local seed=0,1,2 tracking.uri=http://127.0.0.1:5000`
_target_: hydra_plugins.hydra_submitit_launcher.submitit_launcher.LocalLauncher
submitit_folder: ${hydra.sweep.dir}/.submitit/%j   # submitit's pickles and each job's log
timeout_min: 120          # a job still running after this is killed
cpus_per_task: 1          # htamp trains on one torch thread (torch_threads)
gpus_per_node: 0
tasks_per_node: 1
mem_gb: 4                 # the default pipeline peaks below 1 GB
nodes: 1
name: ${hydra.job.name}
stderr_to_stdout: false
