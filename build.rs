//! Generates include/wormgear.h from the Rust source with cbindgen (configured by
//! cbindgen.toml). The header is committed; CI rebuilds and fails if it changed.

use std::path::Path;

fn main() {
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
