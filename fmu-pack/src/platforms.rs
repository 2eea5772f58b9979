//! The binaries an FMU carries, by FMI 2.0 platform. By default only the host's
//! (`binaries/linux64`, the workspace's release build); with `--all-platforms` every one this
//! machine can build, each from one pure-Rust math library so that they compute the same
//! bits (src/trig.rs):
//!
//! - `linux64`: x86_64 Linux against glibc 2.17 (RHEL/CentOS 7 and everything since), with
//!   `cargo zigbuild --target x86_64-unknown-linux-gnu.2.17` (`pip install cargo-zigbuild
//!   ziglang`) and the usual stable toolchain;
//! - `win64`: x86_64 Windows (`x86_64-pc-windows-gnu`, msvcrt), with a toolchain whose
//!   standard library can be built from source for that target: Debian's `rustc-web`,
//!   `cargo-web` and `rust-web-src` (`-Z build-std`, RUSTC_BOOTSTRAP=1) and the mingw-w64
//!   linker (`gcc-mingw-w64-x86-64`). Static libgcc: the DLL needs only system DLLs.
//!
//! darwin cannot be built here: no macOS SDK is in any registry this machine reaches.

use crate::error::{PackError, Result, io};
use std::path::{Path, PathBuf};
use std::process::Command;

/// One FMI 2.0 platform's binaries: where a build put them, and how a library is named.
#[derive(Clone, Debug)]
pub struct Binaries {
    /// The FMU's `binaries/` folder: `linux64`, `win64`.
    pub platform: &'static str,
    /// FMI 3.0's name of the same platform: `x86_64-linux`, `x86_64-windows`.
    pub platform3: &'static str,
    pub dir: PathBuf,
    /// The file a crate's library `stem` (`wormgear`, `motor`) is built as.
    prefix: &'static str,
    suffix: &'static str,
}

impl Binaries {
    pub fn library(&self, stem: &str) -> PathBuf {
        self.dir.join(format!("{}{stem}.{}", self.prefix, self.suffix))
    }

    /// The entry of the FMU's binary of model `identifier`.
    pub fn entry(&self, identifier: &str) -> String {
        format!("binaries/{}/{identifier}.{}", self.platform, self.suffix)
    }

    /// The entry of the same binary in an FMI 3.0 archive.
    pub fn entry3(&self, identifier: &str) -> String {
        format!("binaries/{}/{identifier}.{}", self.platform3, self.suffix)
    }
}

/// The host's binaries: the workspace's release build.
pub fn host(release: &Path) -> Binaries {
    linux64_in(release.to_path_buf())
}

/// linux64 shared libraries in `dir`.
fn linux64_in(dir: PathBuf) -> Binaries {
    Binaries {
        platform: "linux64",
        platform3: "x86_64-linux",
        dir,
        prefix: "lib",
        suffix: "so",
    }
}

/// win64 DLLs in `dir`.
fn win64_in(dir: PathBuf) -> Binaries {
    Binaries {
        platform: "win64",
        platform3: "x86_64-windows",
        dir,
        prefix: "",
        suffix: "dll",
    }
}

/// Where the linux64 (zigbuild) and win64 builds put their libraries.
fn linux64_dir(target: &Path) -> PathBuf {
    target.join("x86_64-unknown-linux-gnu").join("release")
}

fn win64_dir(target: &Path) -> PathBuf {
    target.join("win").join("x86_64-pc-windows-gnu").join("release")
}

/// The crates built for every platform: the worm gear's FMU binary, the C library (its
/// win64 import library links the C++ example), and the drivetrain's motor and load.
const PACKAGES: [&str; 4] = ["wormgear-fmu", "wormgear-capi", "drivetrain-motor", "drivetrain-load"];

/// The library stem of the worm gear's FMU binary (the `wormgear-fmu` crate).
pub const FMU_LIBRARY: &str = "wormgear_fmu";

fn cargo_args(extra: &[&str]) -> Vec<String> {
    let mut args = vec!["--release".to_string(), "--lib".to_string()];
    for p in PACKAGES {
        args.extend(["-p".to_string(), p.to_string()]);
    }
    args.extend(extra.iter().map(ToString::to_string));
    args
}

fn run(mut command: Command, what: &str, hint: &str) -> Result<()> {
    eprintln!("fmu-pack: building {what}");
    let status = command
        .status()
        .map_err(|e| PackError::Build(format!("cannot run the build of {what}: {e} ({hint})")))?;
    if status.success() {
        Ok(())
    } else {
        Err(PackError::Build(format!(
            "the build of {what} failed ({status}; {hint})"
        )))
    }
}

/// linux64 against glibc 2.17, with cargo-zigbuild.
fn linux64(root: &Path, target: &Path) -> Result<Binaries> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut c = Command::new(cargo);
    c.arg("zigbuild")
        .args(cargo_args(&["--target", "x86_64-unknown-linux-gnu.2.17"]))
        .current_dir(root);
    run(
        c,
        "linux64 (glibc 2.17, cargo zigbuild)",
        "it needs `pip install cargo-zigbuild ziglang`",
    )?;
    Ok(linux64_in(linux64_dir(target)))
}

/// win64 with a toolchain that builds its standard library for x86_64-pc-windows-gnu
/// (WORMGEAR_WINDOWS_CARGO and WORMGEAR_WINDOWS_RUSTC, default Debian's /usr/bin/cargo and
/// /usr/bin/rustc), in a target directory of its own (another compiler's artifacts),
/// stripped and without time stamps (its RUSTFLAGS are set here).
fn win64(root: &Path, target: &Path) -> Result<Binaries> {
    let cargo = std::env::var("WORMGEAR_WINDOWS_CARGO").unwrap_or_else(|_| "/usr/bin/cargo".into());
    let rustc = std::env::var("WORMGEAR_WINDOWS_RUSTC").unwrap_or_else(|_| "/usr/bin/rustc".into());
    let dir = target.join("win");
    let mut c = Command::new(cargo);
    c.arg("build")
        .args(cargo_args(&[
            "--target",
            "x86_64-pc-windows-gnu",
            "-Z",
            "build-std=std,panic_abort",
            "--target-dir",
        ]))
        .arg(&dir)
        .env("RUSTC", &rustc)
        .env("RUSTC_BOOTSTRAP", "1")
        .env_remove("RUSTDOC")
        .env("CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER", "x86_64-w64-mingw32-gcc")
        // The same bytes from every build: GNU ld stamps a PE's header and export table
        // with the time, and its symbol table names the linker's temporary files (the
        // exports are in the export table, which stays).
        .env(
            "CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS",
            "-C strip=symbols -C link-arg=-Wl,--no-insert-timestamp",
        )
        .current_dir(root);
    run(
        c,
        "win64 (x86_64-pc-windows-gnu, -Z build-std)",
        "it needs Debian's rustc-web, cargo-web, rust-web-src and gcc-mingw-w64-x86-64",
    )?;
    Ok(win64_in(win64_dir(target)))
}

/// Builds every platform's binaries of the FMU crates.
pub fn build_all(root: &Path, target: &Path) -> Result<Vec<Binaries>> {
    Ok(vec![linux64(root, target)?, win64(root, target)?])
}

/// The binaries already built for every platform (`--all-platforms --no-build`).
pub fn built(target: &Path) -> Vec<Binaries> {
    vec![linux64_in(linux64_dir(target)), win64_in(win64_dir(target))]
}

/// Reads a platform's library of `stem`, saying which build makes it when it is missing.
pub fn read_library(b: &Binaries, stem: &str) -> Result<Vec<u8>> {
    let path = b.library(stem);
    if !path.is_file() {
        return Err(PackError::Build(format!(
            "the {} library {} is missing: build it (fmu-pack --all-platforms without --no-build)",
            b.platform,
            path.display()
        )));
    }
    std::fs::read(&path).map_err(io("read", &path))
}
