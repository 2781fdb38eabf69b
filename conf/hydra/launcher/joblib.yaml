# Local parallel jobs in worker processes (hydra-joblib-launcher): `htamp -m hydra/launcher=joblib ...`.
# Hydra's defaults, with the jobs' count settable: hydra.launcher.n_jobs=2.
_target_: hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher
n_jobs: -1                # concurrent jobs; -1: one per CPU (each job uses torch_threads threads)
backend: null
prefer: processes
require: null
verbose: 0
timeout: null
pre_dispatch: 2*n_jobs
batch_size: auto
temp_folder: null
max_nbytes: null
mmap_mode: r
