//! The build stamp of the files this crate writes: `WORMGEAR_GIT_COMMIT`, the commit the
//! run records name (with `-modified` when the tree had uncommitted changes).

/// The commit every saved file's provenance names (`unknown` outside a git checkout).
fn git_commit() {
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    let dirty = std::process::Command::new("git")
        .args(["status", "--porcelain", "--untracked-files=no"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .is_some_and(|o| !o.stdout.is_empty());
    println!(
        "cargo:rustc-env=WORMGEAR_GIT_COMMIT={commit}{}",
        if dirty { "-modified" } else { "" }
    );
    // Rebuilt when the commit changes (HEAD and the branch it names), not on every index
    // refresh: "-modified" says the tree had uncommitted changes when this was built.
    println!("cargo:rerun-if-changed=../.git/HEAD");
    if let Ok(head) = std::fs::read_to_string("../.git/HEAD")
        && let Some(branch) = head.trim().strip_prefix("ref: ")
    {
        // A packed ref has no file of its own (watching a missing file would rebuild always).
        let loose = format!("../.git/{branch}");
        if std::path::Path::new(&loose).exists() {
            println!("cargo:rerun-if-changed={loose}");
        } else if std::path::Path::new("../.git/packed-refs").exists() {
            println!("cargo:rerun-if-changed=../.git/packed-refs");
        }
    }
}

fn main() {
    git_commit();
}
