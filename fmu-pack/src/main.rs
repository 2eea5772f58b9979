//! `fmu-pack`: builds the release cdylib and packs `WormGear.fmu`:
//!
//! ```text
//! binaries/linux64/WormGear.so   the cdylib, renamed to the model identifier
//! modelDescription.xml           the repository's file, checked against the variable table
//! documentation/index.html       the README's user guide and the variable table
//! ```
//!
//! The archive is deterministic (fixed entry order, timestamps and permissions). After
//! writing, it is reopened and checked. `--run` then runs the default experiment through
//! the packed binary's FMI functions and writes the results as CSV.

mod doc;
mod drivetrain;
mod error;
mod runner;

use clap::Parser;
use error::{PackError, Result, io};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use wormgear::fmi::config::MODEL_IDENTIFIER;
use wormgear::fmi::xml::check_model_description;

#[derive(Parser, Debug)]
#[command(version, about = "Build and pack the wormgear FMI 2.0 Co-Simulation FMU")]
struct Args {
    /// Where to write the FMU.
    #[arg(long, default_value = "WormGear.fmu")]
    out: PathBuf,
    /// Do not run `cargo build --release`; use the library as it is.
    #[arg(long)]
    no_build: bool,
    /// The shared library to pack (default: target/release/libwormgear.so).
    #[arg(long)]
    lib: Option<PathBuf>,
    /// After packing, run the default experiment from the packed binary.
    #[arg(long)]
    run: bool,
    /// Directory for the results of `--run`.
    #[arg(long, default_value = "out")]
    results: PathBuf,
    /// Also build and pack the drivetrain example: Motor.fmu, Load.fmu and
    /// examples/drivetrain/Drivetrain.ssp (SystemStructure.ssd and the three FMUs).
    #[arg(long)]
    drivetrain: bool,
}

const SO_ENTRY: &str = "binaries/linux64/WormGear.so";
const MD_ENTRY: &str = "modelDescription.xml";
const DOC_ENTRY: &str = "documentation/index.html";

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fmu-pack lives in the workspace")
        .to_path_buf()
}

pub(crate) fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(io("read", path))
}

pub(crate) fn read_text(path: &Path) -> Result<String> {
    String::from_utf8(read(path)?).map_err(|_| PackError::NotUtf8(path.to_path_buf()))
}

/// `cargo build --release ARGS` in the workspace (`what` names it in messages).
pub(crate) fn cargo_build(root: &Path, args: &[&str], what: &str) -> Result<()> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    eprintln!("fmu-pack: building {what} (cargo build --release {})", args.join(" "));
    let status = Command::new(cargo)
        .arg("build")
        .arg("--release")
        .args(args)
        .current_dir(root)
        .status()
        .map_err(io("run", "cargo"))?;
    if status.success() {
        Ok(())
    } else {
        Err(PackError::Build(format!("cargo build of {what} failed ({status})")))
    }
}

fn build_library(root: &Path) -> Result<()> {
    cargo_build(root, &["--lib", "-p", "wormgear"], "the release library")
}

/// Where cargo puts the release build.
pub(crate) fn release_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"))
        .join("release")
}

fn default_lib(root: &Path) -> PathBuf {
    release_dir(root).join("libwormgear.so")
}

pub(crate) fn write_fmu(out: &Path, entries: &[(&str, &[u8], u32)]) -> Result<()> {
    let file = std::fs::File::create(out).map_err(io("create", out))?;
    let mut zip = zip::ZipWriter::new(file);
    for (name, bytes, mode) in entries {
        // Fixed time stamp and permissions: the same input gives the same bytes.
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(*mode);
        zip.start_file(*name, options)?;
        zip.write_all(bytes).map_err(io("write", out))?;
    }
    zip.finish()?;
    Ok(())
}

/// Reopens the FMU and checks its layout and model description.
fn verify(out: &Path, library: &[u8]) -> Result<()> {
    let file = std::fs::File::open(out).map_err(io("reopen", out))?;
    let mut zip = zip::ZipArchive::new(file)?;
    let names: Vec<String> = zip
        .file_names()
        .map(|n| n.map(|s| s.to_string()))
        .collect::<std::result::Result<_, _>>()?;
    let expected = [SO_ENTRY, MD_ENTRY, DOC_ENTRY];
    if names != expected {
        return Err(PackError::Layout {
            found: names,
            expected: expected.map(String::from).to_vec(),
        });
    }
    let mut md = String::new();
    zip.by_name(MD_ENTRY)?
        .read_to_string(&mut md)
        .map_err(io("read the model description in", out))?;
    let diffs = check_model_description(&md);
    if !diffs.is_empty() {
        return Err(PackError::ModelDescription {
            path: out.join(MD_ENTRY),
            diffs,
            hint: "",
        });
    }
    let mut so = Vec::new();
    zip.by_name(SO_ENTRY)?
        .read_to_end(&mut so)
        .map_err(io("read the binary in", out))?;
    if so != library {
        return Err(PackError::BinaryMismatch);
    }
    Ok(())
}

fn run(args: &Args) -> Result<()> {
    let root = workspace_root();
    if !args.no_build {
        build_library(&root)?;
    }
    let lib_path = args.lib.clone().unwrap_or_else(|| default_lib(&root));
    if !lib_path.is_file() {
        return Err(PackError::Build(format!(
            "the shared library {} is missing: build it with `cargo build --release --lib` or pass --lib",
            lib_path.display()
        )));
    }
    let library = read(&lib_path)?;
    let md_path = root.join(MD_ENTRY);
    let md = read_text(&md_path)?;
    let diffs = check_model_description(&md);
    if !diffs.is_empty() {
        let hint = " (regenerate it with `cargo run --example model_description > modelDescription.xml`)";
        return Err(PackError::ModelDescription {
            path: md_path,
            diffs,
            hint,
        });
    }
    let readme = read_text(&root.join("README.md"))?;
    let html = doc::index_html(&readme)?;
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io("create", dir))?;
    }
    write_fmu(
        &args.out,
        &[
            (SO_ENTRY, &library, 0o755),
            (MD_ENTRY, md.as_bytes(), 0o644),
            (DOC_ENTRY, html.as_bytes(), 0o644),
        ],
    )?;
    verify(&args.out, &library)?;
    let fmu = std::fs::canonicalize(&args.out).unwrap_or_else(|_| args.out.clone());
    println!("{}", fmu.display());
    eprintln!(
        "fmu-pack: wrote {} ({MODEL_IDENTIFIER}, {} bytes), layout and model description verified",
        fmu.display(),
        std::fs::metadata(&fmu).map(|m| m.len()).unwrap_or(0)
    );
    if args.run {
        let csv = runner::run_default_experiment(&fmu, &args.results)?;
        println!("{}", csv.display());
    }
    if args.drivetrain {
        let ssp = drivetrain::pack(&root, &fmu, !args.no_build)?;
        println!("{}", ssp.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmu-pack: error: {e}");
            ExitCode::FAILURE
        }
    }
}
