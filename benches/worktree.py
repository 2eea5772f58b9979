"""The `wormgear` CLI of another commit, for the benchmarks that compare against the code
before: built from a git worktree under target/, in a target directory of its own."""

import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def build_cli(rev, name):
    """The wormgear binary of `rev`, built in the worktree target/`name`/src."""
    src = ROOT / "target" / name / "src"
    if not (src / "Cargo.toml").exists():
        src.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run(["git", "worktree", "add", "--detach", "--force", str(src), rev], cwd=ROOT, check=True,
                       capture_output=True)
    subprocess.run(["git", "checkout", "--detach", "--quiet", rev], cwd=src, check=True)
    # Before the workspace split the CLI was the root package's binary; after it, wormgear-cli's.
    package = ["-p", "wormgear-cli"] if (src / "cli" / "Cargo.toml").exists() else []
    subprocess.run(["cargo", "build", "--release", "--quiet", *package, "--bin", "wormgear", "--target-dir",
                    str(src.parent / "target")], cwd=src, check=True)
    return src.parent / "target" / "release" / "wormgear"
