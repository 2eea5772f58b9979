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
mod runner;

use clap::Parser;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use wormgear::fmi::xml::{MODEL_IDENTIFIER, check_model_description};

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

fn read(path: &Path, what: &str) -> Result<Vec<u8>, String> {
    std::fs::read(path).map_err(|e| format!("cannot read the {what} at {}: {e}", path.display()))
}

fn build_library(root: &Path) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    eprintln!("fmu-pack: building the release library (cargo build --release --lib -p wormgear)");
    let status = Command::new(cargo)
        .args(["build", "--release", "--lib", "-p", "wormgear"])
        .current_dir(root)
        .status()
        .map_err(|e| format!("cannot run cargo: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("cargo build failed ({status})"))
    }
}

fn default_lib(root: &Path) -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    target.join("release").join("libwormgear.so")
}

fn write_fmu(out: &Path, entries: &[(&str, &[u8], u32)]) -> Result<(), String> {
    let file = std::fs::File::create(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    for (name, bytes, mode) in entries {
        // Fixed time stamp and permissions: the same input gives the same bytes.
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(*mode);
        zip.start_file(*name, options).map_err(|e| format!("zip: {e}"))?;
        zip.write_all(bytes).map_err(|e| format!("zip: {e}"))?;
    }
    zip.finish().map_err(|e| format!("zip: {e}"))?;
    Ok(())
}

/// Reopens the FMU and checks its layout and model description.
fn verify(out: &Path, library: &[u8]) -> Result<(), String> {
    let file = std::fs::File::open(out).map_err(|e| format!("cannot reopen {}: {e}", out.display()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{} is not a valid zip: {e}", out.display()))?;
    let names: Vec<String> = zip
        .file_names()
        .map(|n| n.map(|s| s.to_string()))
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    let expected = [SO_ENTRY, MD_ENTRY, DOC_ENTRY];
    if names != expected {
        return Err(format!("unexpected FMU layout {names:?}, expected {expected:?}"));
    }
    let mut md = String::new();
    zip.by_name(MD_ENTRY)
        .map_err(|e| e.to_string())?
        .read_to_string(&mut md)
        .map_err(|e| e.to_string())?;
    let diffs = check_model_description(&md);
    if !diffs.is_empty() {
        return Err(format!(
            "the packed modelDescription.xml differs from the variable table:\n  {}",
            diffs.join("\n  ")
        ));
    }
    let mut so = Vec::new();
    zip.by_name(SO_ENTRY)
        .map_err(|e| e.to_string())?
        .read_to_end(&mut so)
        .map_err(|e| e.to_string())?;
    if so != library {
        return Err("the packed binary differs from the library".into());
    }
    Ok(())
}

fn run(args: &Args) -> Result<(), String> {
    let root = workspace_root();
    if !args.no_build {
        build_library(&root)?;
    }
    let lib_path = args.lib.clone().unwrap_or_else(|| default_lib(&root));
    if !lib_path.is_file() {
        return Err(format!(
            "the shared library {} is missing: build it with `cargo build --release --lib` or pass --lib",
            lib_path.display()
        ));
    }
    let library = read(&lib_path, "shared library")?;
    let md_path = root.join(MD_ENTRY);
    let md = String::from_utf8(read(&md_path, "model description")?)
        .map_err(|_| "modelDescription.xml is not UTF-8".to_string())?;
    let diffs = check_model_description(&md);
    if !diffs.is_empty() {
        return Err(format!(
            "{} differs from the variable table (regenerate it with `cargo run --example model_description > modelDescription.xml`):\n  {}",
            md_path.display(),
            diffs.join("\n  ")
        ));
    }
    let readme = String::from_utf8(read(&root.join("README.md"), "README")?)
        .map_err(|_| "README.md is not UTF-8".to_string())?;
    let html = doc::index_html(&readme)?;
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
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
