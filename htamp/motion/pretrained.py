"""Where ``motion.pretrained`` points: the shipped policy, a file, or an MLflow run."""

from __future__ import annotations

import re
import tempfile
from pathlib import Path

from htamp.learn.policy import MotionPolicy, load_policy

ASSETS = Path(__file__).resolve().parents[1] / "assets"
"""Directory of the files shipped inside the package."""
PACKAGED_POLICY = ASSETS / "motion_policy.pt"
"""The shipped motion policy (``motion.pretrained=package``, ``htamp motion=pretrained``)."""
POLICY_ARTIFACT = "policy.pt"
"""Name of the policy file among a motion stage run's artifacts."""
_RUN_ID = re.compile(r"^[0-9a-f]{32}$")


def pretrained_kind(spec: str) -> str:
    """What ``spec`` names: ``package``, ``file`` (a path) or ``run`` (an MLflow run id).

    Raises:
        ValueError: ``spec`` is none of these.
    """
    if spec == "package":
        return "package"
    path = Path(spec).expanduser()
    if path.suffix == ".pt" or "/" in spec or path.exists():
        return "file"
    if _RUN_ID.match(spec):
        return "run"
    raise ValueError(
        f"motion.pretrained={spec!r} is neither 'package', a policy file (.pt) nor an "
        "MLflow run id (32 hex digits)"
    )


def check_pretrained(spec: str) -> None:
    """Validate ``spec`` without the store: a policy file is read and its architecture
    checked (nothing is built); a run id is checked when it is fetched.

    Raises:
        ValueError: a bad spec, or a file that is not a valid motion policy.
        FileNotFoundError: a path that does not exist.
    """
    if pretrained_kind(spec) == "file":
        load_policy(Path(spec).expanduser())


def resolve_pretrained(spec: str, tracking_uri: str | None = None) -> tuple[MotionPolicy, str]:
    """Load the policy ``spec`` names; returns it and a description of where it came from.

    ``spec`` is ``package`` (the shipped policy), a path to a policy file, or an MLflow
    run id (of a motion stage run, or of the ``htamp`` invocation that contains one).

    Raises:
        ValueError: ``spec`` is none of these, or the file is not a motion policy.
        FileNotFoundError: a path that does not exist.
        LookupError: a run id with no policy in the store.
    """
    kind = pretrained_kind(spec)
    if kind == "package":
        if not PACKAGED_POLICY.is_file():
            raise FileNotFoundError(
                f"the shipped motion policy {PACKAGED_POLICY} is missing from this "
                "installation (regenerate it: tools/make_pretrained.py)"
            )
        return load_policy(PACKAGED_POLICY), f"package:{PACKAGED_POLICY.name}"
    if kind == "file":
        path = Path(spec).expanduser()
        return load_policy(path), str(path)
    from htamp.tracking.artifacts import download_run_artifact

    with tempfile.TemporaryDirectory(prefix="htamp-artifact-") as scratch:
        local = download_run_artifact(
            spec, POLICY_ARTIFACT, stage="motion", uri=tracking_uri, dst=scratch
        )
        return load_policy(local), f"mlflow-run:{spec}"
