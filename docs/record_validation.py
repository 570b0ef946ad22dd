"""Record the validation run that ``make docs`` just made, for ``make docs-fast``.

``python docs/record_validation.py SOURCE_DIR [RECORD_DIR]`` copies the agreement records that
the validation tests wrote to ``SOURCE_DIR`` (``RIDELAB_AGREEMENT_DIR``) into one committed file,
``docs/validation_record/agreement.jsonl``, with ``run.json`` saying when, at which commit and
with which ridelab version the tests ran. ``make docs-fast`` builds the validation matrix from
that record without running the tests, and the page names the run it comes from.
"""

from __future__ import annotations

import datetime as dt
import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _commit() -> str:
    try:
        out = subprocess.run(["git", "-C", str(HERE), "rev-parse", "HEAD"], capture_output=True,
                             text=True, check=True)  # fmt: skip
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    dirty = subprocess.run(["git", "-C", str(HERE), "status", "--porcelain", "--", "src", "tests"],
                           capture_output=True, text=True).stdout.strip()  # fmt: skip
    return out.stdout.strip() + (" (with uncommitted changes)" if dirty else "")


def record(source: Path, target: Path) -> Path:
    """Copy every record line of ``source/*.jsonl`` into ``target/agreement.jsonl`` (sorted,
    so that a rerun with the same results changes only the times) and write ``run.json``."""
    lines = []
    for path in sorted(source.glob("*.jsonl")):
        lines += [line for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]
    if not lines:
        raise SystemExit(f"record_validation: no agreement records in {source}")
    records = [json.loads(line) for line in lines]
    times = [r["time"] for r in records if "time" in r]
    import ridelab

    target.mkdir(parents=True, exist_ok=True)
    (target / "agreement.jsonl").write_text(
        "".join(json.dumps(r, sort_keys=True) + "\n" for r in records), encoding="utf-8"
    )
    run = {
        "recorded_utc": dt.datetime.fromtimestamp(max(times), dt.UTC).isoformat(timespec="seconds")
        if times
        else dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "commit": _commit(),
        "ridelab_version": ridelab.__version__,
        "records": len(records),
        "command": "make docs (pytest tests/validation with RIDELAB_AGREEMENT_DIR set)",
    }
    (target / "run.json").write_text(json.dumps(run, indent=2) + "\n", encoding="utf-8")
    return target


if __name__ == "__main__":
    src = Path(sys.argv[1])
    dst = Path(sys.argv[2]) if len(sys.argv) > 2 else HERE / "validation_record"
    print(f"validation run recorded in {record(src, dst)}")
