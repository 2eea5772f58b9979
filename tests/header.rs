//! include/wormgear.h is generated from the source by cbindgen (configured by hand in
//! cbindgen.toml) and committed. This test regenerates it and fails when the committed file
//! is stale; `WORMGEAR_WRITE_HEADER=1 cargo test --test header` writes the fresh one.
//! (A test, not a build script, so that building the FMU does not compile cbindgen.)

use std::path::Path;

#[test]
fn the_committed_header_is_what_cbindgen_generates() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(root.join("cbindgen.toml")).expect("cbindgen.toml parses");
    let header = cbindgen::Builder::new()
        .with_crate(root)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header");
    let mut fresh = Vec::new();
    header.write(&mut fresh);
    let path = root.join("include/wormgear.h");
    if std::env::var_os("WORMGEAR_WRITE_HEADER").is_some() {
        std::fs::write(&path, &fresh).expect("writes include/wormgear.h");
        return;
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == fresh,
        "include/wormgear.h is stale: regenerate it with `WORMGEAR_WRITE_HEADER=1 cargo test --release --test header` and commit it"
    );
}
