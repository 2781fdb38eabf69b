"""Where ``motion.pretrained`` points: the shipped policy, a file, or an MLflow run."""

from __future__ import annotations

import re
from pathlib import Path

from htamp.learn.policy import MotionPolicy, load_policy

ASSETS = Path(__file__).resolve().parents[1] / "assets"
"""Directory of the files shipped inside the package."""
PACKAGED_POLICY = ASSETS / "motion_policy.pt"
"""The shipped motion policy (``motion.pretrained=package``, ``htamp motion=pretrained``)."""
POLICY_ARTIFACT = "policy.pt"
"""Name of the policy file among a motion stage run's artifacts."""
_RUN_ID = re.compile(r"^[0-9a-f]{32}$")


def resolve_pretrained(spec: str, tracking_uri: str | None = None) -> tuple[MotionPolicy, str]:
    """Load the policy ``spec`` names; returns it and a description of where it came from.

    ``spec`` is ``package`` (the shipped policy), a path to a policy file, or an MLflow
    run id (of a motion stage run, or of the ``htamp`` invocation that contains one).

    Raises:
        ValueError: ``spec`` is none of these, or the file is not a motion policy.
        FileNotFoundError: a path that does not exist.
        LookupError: a run id with no policy in the store.
    """
    if spec == "package":
        if not PACKAGED_POLICY.is_file():
            raise FileNotFoundError(f"the shipped motion policy {PACKAGED_POLICY} is missing from this "
                                    "installation (regenerate it: bench/make_pretrained.py)")
        return load_policy(PACKAGED_POLICY), f"package:{PACKAGED_POLICY.name}"
    path = Path(spec).expanduser()
    if path.suffix == ".pt" or path.exists():
        return load_policy(path), str(path)
    if _RUN_ID.match(spec):
        from htamp.tracking.artifacts import download_run_artifact

        local = download_run_artifact(spec, POLICY_ARTIFACT, stage="motion", uri=tracking_uri)
        return load_policy(local), f"mlflow-run:{spec}"
    raise ValueError(f"motion.pretrained={spec!r} is neither 'package', a policy file (.pt) nor an "
                     "MLflow run id (32 hex digits)")
