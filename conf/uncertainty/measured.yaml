# Probabilities estimated by flying the trained motion policy in this scenario's PyBullet
# warehouse (pick attempts per slot, simultaneous opposite moves), logged with intervals.
kind: measured
