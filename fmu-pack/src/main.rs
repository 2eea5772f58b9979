//! `fmu-pack`: builds the release cdylib and packs `WormGear.fmu` (FMI 2.0):
//!
//! ```text
//! binaries/linux64/WormGear.so   the cdylib, renamed to the model identifier
//! modelDescription.xml           the repository's file, checked against the variable table
//! documentation/index.html       the book's FMU chapters (docs/fmu.md, model-exchange.md, drivetrain.md) and the variable table
//! ```
//!
//! and `WormGear-fmi3.fmu` (FMI 3.0) beside it: the same binary (it exports the fmi2* and
//! the fmi3* functions) under `binaries/x86_64-linux/`, and the FMI 3.0 description written
//! from the same table. One archive cannot hold both versions: each has one
//! `modelDescription.xml`, with one `fmiVersion`.
//!
//! The archive is deterministic (fixed entry order, timestamps and permissions). After
//! writing, it is reopened and checked. `--run` then runs the default experiment through
//! the packed binary's FMI functions and writes the results as CSV.

mod doc;
mod drivetrain;
mod error;
mod platforms;
mod runner;

use clap::Parser;
use error::{PackError, Result, io};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use wormgear::fmu::config::MODEL_IDENTIFIER;
use wormgear::fmu::xml::{check_model_description, model_description3};

#[derive(Parser, Debug)]
#[command(
    version,
    about = "Build and pack the wormgear FMUs: FMI 2.0 and FMI 3.0 Co-Simulation"
)]
struct Args {
    /// Where to write the FMI 2.0 FMU.
    #[arg(long, default_value = "WormGear.fmu")]
    out: PathBuf,
    /// Where to write the FMI 3.0 FMU (default: `--out` with `-fmi3` before `.fmu`).
    #[arg(long)]
    out3: Option<PathBuf>,
    /// Do not run `cargo build --release`; use the library as it is.
    #[arg(long)]
    no_build: bool,
    /// The shared library to pack (default: target/release/libwormgear_fmu.so).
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
    /// Carry a binary for every platform this machine can build: linux64 against glibc
    /// 2.17 (cargo zigbuild) and win64 (Debian's rustc-web and mingw-w64), instead of the
    /// host's release build only.
    #[arg(long, conflicts_with = "lib")]
    all_platforms: bool,
}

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
    cargo_build(root, &["--lib", "-p", "wormgear-fmu"], "the FMU's release library")
}

/// The target directory of the workspace.
pub(crate) fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"))
}

/// Where cargo puts the release build.
pub(crate) fn release_dir(root: &Path) -> PathBuf {
    target_dir(root).join("release")
}

/// The binaries to pack: every platform's, or the host's (`--lib` replaces its library).
fn binaries(root: &Path, args: &Args) -> Result<Vec<platforms::Binaries>> {
    let target = target_dir(root);
    if args.all_platforms {
        return if args.no_build {
            Ok(platforms::built(&target))
        } else {
            platforms::build_all(root, &target)
        };
    }
    if !args.no_build {
        build_library(root)?;
    }
    Ok(vec![platforms::host(&release_dir(root))])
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

/// Reopens the FMU and checks its layout, its model description and its binaries.
fn verify(out: &Path, entries: &[(String, Vec<u8>)], check: impl Fn(&str) -> Vec<String>) -> Result<()> {
    let file = std::fs::File::open(out).map_err(io("reopen", out))?;
    let mut zip = zip::ZipArchive::new(file)?;
    let names: Vec<String> = zip
        .file_names()
        .map(|n| n.map(|s| s.to_string()))
        .collect::<std::result::Result<_, _>>()?;
    let mut expected: Vec<String> = entries.iter().map(|e| e.0.clone()).collect();
    expected.extend([MD_ENTRY.to_string(), DOC_ENTRY.to_string()]);
    if names != expected {
        return Err(PackError::Layout { found: names, expected });
    }
    let mut md = String::new();
    zip.by_name(MD_ENTRY)?
        .read_to_string(&mut md)
        .map_err(io("read the model description in", out))?;
    let diffs = check(&md);
    if !diffs.is_empty() {
        return Err(PackError::ModelDescription {
            path: out.join(MD_ENTRY),
            diffs,
            hint: "",
        });
    }
    for (entry, library) in entries {
        let mut so = Vec::new();
        zip.by_name(entry)?
            .read_to_end(&mut so)
            .map_err(io("read the binary in", out))?;
        if &so != library {
            return Err(PackError::BinaryMismatch);
        }
    }
    Ok(())
}

/// The FMU's binaries as (entry, bytes), from `--lib`, the host's build or every platform's.
fn binary_entries(root: &Path, args: &Args, bins: &[platforms::Binaries]) -> Result<Vec<(String, Vec<u8>)>> {
    if let Some(lib) = &args.lib {
        if !lib.is_file() {
            return Err(PackError::Build(format!(
                "the shared library {} is missing: build it with `cargo build --release -p wormgear-fmu --lib` or pass --lib",
                lib.display()
            )));
        }
        return Ok(vec![(
            platforms::host(&release_dir(root)).entry(MODEL_IDENTIFIER),
            read(lib)?,
        )]);
    }
    bins.iter()
        .map(|b| {
            Ok((
                b.entry(MODEL_IDENTIFIER),
                platforms::read_library(b, platforms::FMU_LIBRARY)?,
            ))
        })
        .collect()
}

fn run(args: &Args) -> Result<()> {
    let root = workspace_root();
    let bins = binaries(&root, args)?;
    let entries = binary_entries(&root, args, &bins)?;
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
    let chapters = doc::CHAPTERS
        .iter()
        .map(|c| {
            let path = root.join("docs").join(c);
            let text = read_text(&path)?;
            if text.trim().is_empty() {
                return Err(PackError::NoDocumentation(path));
            }
            Ok(text)
        })
        .collect::<Result<Vec<_>>>()?;
    let html = doc::index_html(&chapters)?;
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io("create", dir))?;
    }
    let mut files: Vec<(&str, &[u8], u32)> = entries.iter().map(|(e, b)| (e.as_str(), b.as_slice(), 0o755)).collect();
    files.extend([(MD_ENTRY, md.as_bytes(), 0o644), (DOC_ENTRY, html.as_bytes(), 0o644)]);
    write_fmu(&args.out, &files)?;
    verify(&args.out, &entries, check_model_description)?;
    let fmu = report(&args.out, "FMI 2.0", bins.iter().map(|b| b.platform));
    pack_fmi3(args, &bins, &entries, &html)?;
    if args.run {
        let csv = runner::run_default_experiment(&fmu, &args.results)?;
        println!("{}", csv.display());
    }
    if args.drivetrain {
        // The host build too with --all-platforms: the model descriptions come from the
        // host's `<name>-model-description` programs (a fresh clone has none yet).
        let ssp = drivetrain::pack(&root, &fmu, !args.no_build, &bins)?;
        println!("{}", ssp.display());
    }
    Ok(())
}

/// Prints the FMU's path (stdout) and what it holds (stderr); returns the path.
fn report<'a>(out: &Path, version: &str, platforms: impl Iterator<Item = &'a str>) -> PathBuf {
    let fmu = std::fs::canonicalize(out).unwrap_or_else(|_| out.to_path_buf());
    println!("{}", fmu.display());
    eprintln!(
        "fmu-pack: wrote {} ({MODEL_IDENTIFIER}, {version}, {} bytes, {}), layout and model description verified",
        fmu.display(),
        std::fs::metadata(&fmu).map(|m| m.len()).unwrap_or(0),
        platforms.collect::<Vec<_>>().join(" and ")
    );
    fmu
}

/// WormGear-fmi3.fmu: the FMI 2.0 archive's binaries under FMI 3.0's platform names, the
/// FMI 3.0 description of the same table, the same documentation.
fn pack_fmi3(args: &Args, bins: &[platforms::Binaries], entries2: &[(String, Vec<u8>)], html: &str) -> Result<()> {
    // The same bytes in the same order: entries2[k] is bins[k]'s binary.
    let entries: Vec<(String, Vec<u8>)> = bins
        .iter()
        .zip(entries2)
        .map(|(b, (_, bytes))| (b.entry3(MODEL_IDENTIFIER), bytes.clone()))
        .collect();
    let md = model_description3();
    let mut files: Vec<(&str, &[u8], u32)> = entries.iter().map(|(e, b)| (e.as_str(), b.as_slice(), 0o755)).collect();
    files.extend([(MD_ENTRY, md.as_bytes(), 0o644), (DOC_ENTRY, html.as_bytes(), 0o644)]);
    let out = args.out3.clone().unwrap_or_else(|| beside(&args.out));
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io("create", dir))?;
    }
    write_fmu(&out, &files)?;
    let same = |found: &str| {
        if found == md {
            vec![]
        } else {
            vec!["the packed FMI 3.0 description differs from the table's".to_string()]
        }
    };
    verify(&out, &entries, same)?;
    report(&out, "FMI 3.0", bins.iter().map(|b| b.platform3));
    Ok(())
}

/// The FMI 3.0 archive's default path: `dir/WormGear.fmu` -> `dir/WormGear-fmi3.fmu`.
fn beside(out: &Path) -> PathBuf {
    let stem = out.file_stem().map(|s| s.to_string_lossy()).unwrap_or_default();
    out.with_file_name(format!("{stem}-fmi3.fmu"))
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
