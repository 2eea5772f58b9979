//! Generates include/wormgear.h from the Rust source with cbindgen (configured by
//! cbindgen.toml). The header is committed; CI rebuilds and fails if it changed.

use std::path::Path;

/// The commit the CLI's run records name (`unknown` outside a git checkout).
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
    println!("cargo:rerun-if-changed=.git/HEAD");
    if let Ok(head) = std::fs::read_to_string(".git/HEAD")
        && let Some(branch) = head.trim().strip_prefix("ref: ")
    {
        // A packed ref has no file of its own (watching a missing file would rebuild always).
        let loose = format!(".git/{branch}");
        if std::path::Path::new(&loose).exists() {
            println!("cargo:rerun-if-changed={loose}");
        } else if std::path::Path::new(".git/packed-refs").exists() {
            println!("cargo:rerun-if-changed=.git/packed-refs");
        }
    }
}

fn main() {
    git_commit();
    println!("cargo:rerun-if-changed=cbindgen.toml");
    println!("cargo:rerun-if-changed=fmi2/src/ffi.rs");
    println!("cargo:rerun-if-changed=src/outputs.rs");
    println!("cargo:rerun-if-changed=src/capi.rs");
    let crate_dir = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let config =
        cbindgen::Config::from_file(Path::new(&crate_dir).join("cbindgen.toml")).expect("cbindgen.toml parses");
    let header = match cbindgen::Builder::new()
        .with_crate(&crate_dir)
        .with_config(config)
        .generate()
    {
        Ok(h) => h,
        Err(e) => {
            // A source that does not parse fails in rustc with a better message.
            println!("cargo:warning=cbindgen could not generate the header: {e}");
            return;
        }
    };
    // Writes only when the content changed, so that builds do not loop.
    header.write_to_file(Path::new(&crate_dir).join("include/wormgear.h"));
}
