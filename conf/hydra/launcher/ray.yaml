# Ray (hydra-ray-launcher, `pip install -e .[cluster]`): every job becomes a Ray task on a
# running Ray cluster. Start one with `ray start --head --port 6379` (and
# `ray start --address HEAD:6379` on each worker node, all with htamp installed in the same
# environment), then `htamp -m hydra/launcher=ray hydra.launcher.ray.init.address=HEAD:6379
# seed=0,1,2,3 tracking.uri=http://HEAD:5000`. With address null, ray.init uses
# $RAY_ADDRESS, or starts a private Ray on this machine for the sweep.
_target_: hydra_plugins.hydra_ray_launcher.ray_launcher.RayLauncher
ray:
  init:
    address: null
    # hydra-ray-launcher 1.2.2 sets a 75 MB object store unless this key exists, which
    # Ray 2.6x refuses when connecting to a running cluster; null: Ray's own default.
    object_store_memory: null
  remote:
    num_cpus: 1           # CPUs Ray reserves per job (htamp trains on one torch thread)
