//! The drivetrain example: packs Motor.fmu and Load.fmu (built on the same `fmi2` layer as
//! WormGear) and the SSP that connects the three, examples/drivetrain/Drivetrain.ssp.
//!
//! ```text
//! Drivetrain.ssp: SystemStructure.ssd   (examples/drivetrain/SystemStructure.ssd)
//!                 resources/Motor.fmu, resources/WormGear.fmu, resources/Load.fmu
//! Motor.fmu, Load.fmu: binaries/linux64/<id>.so, modelDescription.xml (generated from the
//!                 model's variable table by fmi2::simple::model_description, printed by the
//!                 crate's `<name>-model-description` binary: linking two FMU crates into one
//!                 program would clash, as each registers its model for the fmi2 exports)
//! ```

use crate::error::{PackError, Result, io};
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

/// Packs one small FMU and checks what it wrote.
fn pack_simple(root: &Path, name: &str, lib: &str, out: &Path) -> Result<()> {
    let library = read(&release_dir(root).join(lib))?;
    let md = model_description(root, name)?;
    if !md.contains(&format!(r#"modelIdentifier="{name}""#)) {
        return Err(PackError::Build(format!("the model description is not {name}'s")));
    }
    let so = format!("binaries/linux64/{name}.so");
    write_fmu(
        out,
        &[(&so, &library, 0o755), ("modelDescription.xml", md.as_bytes(), 0o644)],
    )?;
    let file = std::fs::File::open(out).map_err(io("reopen", out))?;
    let mut zip = zip::ZipArchive::new(file)?;
    let mut back = String::new();
    zip.by_name("modelDescription.xml")?
        .read_to_string(&mut back)
        .map_err(io("read the model description in", out))?;
    if back != md || zip.len() != 2 {
        return Err(PackError::Layout {
            found: zip.file_names().filter_map(|n| n.ok().map(|s| s.to_string())).collect(),
            expected: vec![so, "modelDescription.xml".into()],
        });
    }
    eprintln!("fmu-pack: wrote {} ({name}, {} bytes)", out.display(), library.len());
    Ok(())
}

/// Packs Motor.fmu, Load.fmu and Drivetrain.ssp next to SystemStructure.ssd; returns the SSP.
pub fn pack(root: &Path, wormgear_fmu: &Path, build_first: bool) -> Result<PathBuf> {
    if build_first {
        build(root)?;
    }
    let dir = root.join("examples").join("drivetrain");
    let motor = dir.join("Motor.fmu");
    let load = dir.join("Load.fmu");
    pack_simple(root, "Motor", "libmotor.so", &motor)?;
    pack_simple(root, "Load", "libload.so", &load)?;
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
