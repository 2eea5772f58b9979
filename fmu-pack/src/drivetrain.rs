//! The drivetrain example: packs Motor.fmu and Load.fmu (built on the same `fmi` layer as
//! WormGear) and the SSP that connects the three, examples/drivetrain/Drivetrain.ssp.
//!
//! ```text
//! Drivetrain.ssp: SystemStructure.ssd   (examples/drivetrain/SystemStructure.ssd)
//!                 resources/Motor.fmu, resources/WormGear.fmu, resources/Load.fmu
//! Motor.fmu, Load.fmu: binaries/linux64/<id>.so, modelDescription.xml (generated from the
//!                 model's variable table by fmi::simple::model_description, printed by the
//!                 crate's `<name>-model-description` binary: linking two FMU crates into one
//!                 program would clash, as each registers its model for the fmi2 exports)
//! ```

use crate::error::{PackError, Result, io};
use crate::platforms::{self, Binaries};
use crate::{cargo_build, read, read_text, release_dir, write_fmu};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

fn build(root: &Path) -> Result<()> {
    cargo_build(
        root,
        &["-p", "drivetrain-motor", "-p", "drivetrain-load"],
        "the motor and load libraries",
    )
}

/// The model description the crate's `<name>-model-description` binary prints.
fn model_description(root: &Path, name: &str) -> Result<String> {
    let exe = release_dir(root).join(format!("{}-model-description", name.to_lowercase()));
    let out = Command::new(&exe).output().map_err(io("run", &exe))?;
    if !out.status.success() {
        return Err(PackError::Build(format!(
            "{name}'s model description failed: {}",
            String::from_utf8_lossy(&out.stderr)
        )));
    }
    String::from_utf8(out.stdout).map_err(|_| PackError::Build(format!("{name}'s model description is not UTF-8")))
}

/// Packs one small FMU (its library `stem` of every platform of `bins`) and checks what it
/// wrote.
fn pack_simple(root: &Path, name: &str, stem: &str, bins: &[Binaries], out: &Path) -> Result<()> {
    let md = model_description(root, name)?;
    if !md.contains(&format!(r#"modelIdentifier="{name}""#)) {
        return Err(PackError::Build(format!("the model description is not {name}'s")));
    }
    let libraries: Vec<(String, Vec<u8>)> = bins
        .iter()
        .map(|b| Ok((b.entry(name), platforms::read_library(b, stem)?)))
        .collect::<Result<_>>()?;
    let mut files: Vec<(&str, &[u8], u32)> = libraries
        .iter()
        .map(|(e, l)| (e.as_str(), l.as_slice(), 0o755))
        .collect();
    files.push(("modelDescription.xml", md.as_bytes(), 0o644));
    write_fmu(out, &files)?;
    let file = std::fs::File::open(out).map_err(io("reopen", out))?;
    let mut zip = zip::ZipArchive::new(file)?;
    let mut back = String::new();
    zip.by_name("modelDescription.xml")?
        .read_to_string(&mut back)
        .map_err(io("read the model description in", out))?;
    if back != md || zip.len() != files.len() {
        let mut expected: Vec<String> = libraries.iter().map(|l| l.0.clone()).collect();
        expected.push("modelDescription.xml".into());
        return Err(PackError::Layout {
            found: zip.file_names().filter_map(|n| n.ok().map(|s| s.to_string())).collect(),
            expected,
        });
    }
    let size: usize = libraries.iter().map(|l| l.1.len()).sum();
    eprintln!("fmu-pack: wrote {} ({name}, {size} bytes of binaries)", out.display());
    Ok(())
}

/// Packs Motor.fmu, Load.fmu and Drivetrain.ssp next to SystemStructure.ssd; returns the SSP.
pub fn pack(root: &Path, wormgear_fmu: &Path, build_first: bool, bins: &[Binaries]) -> Result<PathBuf> {
    if build_first {
        build(root)?;
    }
    let dir = root.join("examples").join("drivetrain");
    let motor = dir.join("Motor.fmu");
    let load = dir.join("Load.fmu");
    pack_simple(root, "Motor", "motor", bins, &motor)?;
    pack_simple(root, "Load", "load", bins, &load)?;
    let ssd = read_text(&dir.join("SystemStructure.ssd"))?;
    let ssp = dir.join("Drivetrain.ssp");
    let (m, w, l) = (read(&motor)?, read(wormgear_fmu)?, read(&load)?);
    write_fmu(
        &ssp,
        &[
            ("SystemStructure.ssd", ssd.as_bytes(), 0o644),
            ("resources/Motor.fmu", &m, 0o644),
            ("resources/WormGear.fmu", &w, 0o644),
            ("resources/Load.fmu", &l, 0o644),
        ],
    )?;
    eprintln!(
        "fmu-pack: wrote {} (SystemStructure.ssd and the three FMUs)",
        ssp.display()
    );
    Ok(ssp)
}
