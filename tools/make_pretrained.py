"""Ship a trained motion policy in the package (``htamp motion=pretrained``).

Regenerate the shipped policy in two commands (the first trains, evaluates and records
it like any run; the second copies its policy file and writes the config and metrics
next to it)::

    htamp stages=[motion] seed=0
    .venv/bin/python tools/make_pretrained.py outputs/runs/<day>/<time>/motion/policy.pt

A policy trained otherwise records its command with ``--command`` (the shipped one was
trained by the previous default, on a 2.0 GHz Xeon: its ``regenerate`` lists the
overrides that give that configuration; a seed's training is repeatable on one CPU, not
across CPUs whose float kernels differ).

The source may also be an MLflow run id (of the motion stage run or its invocation).
Writes ``htamp/assets/motion_policy.pt`` (the policy file, every curriculum stage's
weights, its config, metrics and learning curves inside) and
``htamp/assets/motion_policy.json`` (config, metrics and training summary, for reading).
"""

from __future__ import annotations

import argparse
import json
import shlex

from htamp.motion.pretrained import ASSETS, PACKAGED_POLICY, resolve_pretrained

#: The command that trains the shipped policy with the default configuration.
DEFAULT_COMMAND = "htamp stages=[motion] seed=0"


def main() -> None:
    """Copy the policy and write its description."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("source", help="policy.pt of a motion stage run, or an MLflow run id")
    parser.add_argument(
        "--tracking-uri", default=None, help="store of a run id (default outputs/mlflow.db)"
    )
    parser.add_argument(
        "--command",
        default=DEFAULT_COMMAND,
        help="the htamp command that produced the source, recorded with it",
    )
    args = parser.parse_args()
    policy, origin = resolve_pretrained(args.source, args.tracking_uri)
    missing = [k for k in ("config", "metrics", "train") if k not in policy.meta]
    if missing:
        raise SystemExit(
            f"make_pretrained: {args.source} lacks {', '.join(missing)}: ship a policy "
            "written by the motion stage (htamp stages=[motion])"
        )
    ASSETS.mkdir(parents=True, exist_ok=True)
    policy.spec["meta"] = {**policy.meta, "produced_by": args.command}
    policy.save(PACKAGED_POLICY)
    info = {
        "produced_by": args.command,
        "algo": policy.spec["algo"],
        "stages": list(policy.stages),
        "metrics": policy.meta["metrics"],
        "train": policy.meta["train"],
        "config": policy.meta["config"],
        "regenerate": [
            args.command,
            ".venv/bin/python tools/make_pretrained.py outputs/runs/<day>/<time>/motion/policy.pt"
            + (
                f" --command {shlex.quote(args.command)}" if args.command != DEFAULT_COMMAND else ""
            ),
        ],
    }
    description = PACKAGED_POLICY.with_suffix(".json")
    description.write_text(json.dumps(info, indent=2) + "\n")
    print(
        f"wrote {PACKAGED_POLICY} ({PACKAGED_POLICY.stat().st_size / 1024:.0f} KiB) and {description.name}"
    )
    for name, value in info["metrics"].items():
        print(f"  {name:40s} {value:.4g}")


if __name__ == "__main__":
    main()
