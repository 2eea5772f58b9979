//! include/wormgear.h is generated from the source and committed. This test regenerates it
//! and fails when the committed file is stale; `WORMGEAR_WRITE_HEADER=1 cargo test -p
//! wormgear-capi --test header` writes the fresh one. (A test, not a build script, so that
//! building the libraries does not compile cbindgen.)
//!
//! Two parts:
//! - the `wg_*` API of this crate, by cbindgen (configured by hand in capi/cbindgen.toml);
//! - the `fmi2*` prototypes of the FMU's binary. Its exports are defined by the `fmi`
//!   crate's `register_fmu!` (a macro cbindgen does not expand), so they are written here from
//!   the same list the macro expands (fmi/src/exports.rs), each documented by the first
//!   paragraphs of its implementation's doc comment (fmi/src/fmi2/ffi.rs). tests/c/header_check.c
//!   compiles them against the standard's own headers.

use std::collections::HashMap;
use std::fmt::Write;
use std::path::Path;

/// A Rust type of an export's signature as C writes it.
fn c_type(rust: &str) -> String {
    let t = rust.trim();
    if let Some(rest) = t.strip_prefix("*const ") {
        return format!("const {} *", c_type(rest));
    }
    if let Some(rest) = t.strip_prefix("*mut ") {
        return format!("{} *", c_type(rest));
    }
    match t {
        "usize" => "size_t".into(),
        "c_char" => "char".into(),
        _ => t.into(),
    }
}

/// `T *` or `T` followed by a name, as cbindgen spaces it (`const T *name`).
fn declaration(ty: &str, name: &str) -> String {
    if ty.ends_with('*') {
        format!("{ty}{name}")
    } else {
        format!("{ty} {name}")
    }
}

/// The `///` comment above each `fn NAME(` of `source`, by name.
fn doc_comments(source: &str) -> HashMap<String, Vec<String>> {
    let mut docs = HashMap::new();
    let mut pending: Vec<String> = Vec::new();
    for line in source.lines() {
        let l = line.trim_start();
        if let Some(d) = l.strip_prefix("///") {
            pending.push(d.strip_prefix(' ').unwrap_or(d).to_string());
        } else if l.starts_with("#[") {
        } else if let Some(pos) = l.find("extern \"C\" fn ") {
            let name: String = l[pos + 14..].chars().take_while(|c| c.is_alphanumeric()).collect();
            docs.insert(name, std::mem::take(&mut pending));
        } else {
            pending.clear();
        }
    }
    docs
}

/// The FMI 2.0 prototypes of the FMU's binary, from the export list.
fn fmi2_prototypes(root: &Path) -> String {
    let exports = std::fs::read_to_string(root.join("fmi/src/exports.rs")).expect("reads fmi/src/exports.rs");
    let docs =
        doc_comments(&std::fs::read_to_string(root.join("fmi/src/fmi2/ffi.rs")).expect("reads fmi/src/fmi2/ffi.rs"));
    let mut out = String::from(
        "\n/*\n * The FMI 2.0 functions of the FMU's binary (WormGear.so, libwormgear_fmu), in the order of\n * the standard's fmi2FunctionTypes.h.\n */\n\n#ifdef __cplusplus\nextern \"C\" {\n#endif  // __cplusplus\n",
    );
    let mut count = 0;
    for line in exports.lines() {
        let Some(rest) = line.trim().strip_prefix("$crate::__fmi_export! { $fmu; ") else {
            continue;
        };
        let rest = rest.trim_end_matches('}').trim();
        let rest = rest
            .trim_start_matches("fmu ")
            .trim_start_matches("unsafe ")
            .trim_start_matches("safe ");
        let (name, tail) = rest.split_once('(').expect("name(args)");
        if !name.starts_with("fmi2") {
            continue;
        }
        let (args, ret) = tail.rsplit_once(')').expect("(args)");
        let ret = ret.trim().strip_prefix("->").map_or("void".to_string(), c_type);
        let params: Vec<String> = args
            .split(", ")
            .filter(|a| !a.is_empty())
            .map(|a| {
                let (n, t) = a.split_once(": ").expect("name: type");
                declaration(&c_type(t), n)
            })
            .collect();
        out.push_str("\n/**\n");
        let doc = docs.get(name).cloned().unwrap_or_default();
        for d in &doc {
            if d.is_empty() {
                out.push_str(" *\n");
            } else {
                let _ = writeln!(out, " * {d}");
            }
        }
        if doc.is_empty() {
            let _ = writeln!(out, " * {name}.");
        }
        out.push_str(" */\n");
        let head = format!("{ret} {name}(");
        let head = if ret.ends_with('*') {
            head.replacen("* ", "*", 1)
        } else {
            head
        };
        if params.is_empty() {
            let _ = writeln!(out, "{head}void);");
        } else {
            let indent = " ".repeat(head.len());
            let _ = writeln!(out, "{head}{});", params.join(&format!(",\n{indent}")));
        }
        count += 1;
    }
    assert_eq!(count, 44, "the FMI 2.0 standard has 44 functions");
    out.push_str("\n#ifdef __cplusplus\n}  // extern \"C\"\n#endif  // __cplusplus\n");
    out
}

#[test]
fn the_committed_header_is_what_the_source_generates() {
    let capi = Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = capi.parent().expect("the workspace");
    let config = cbindgen::Config::from_file(capi.join("cbindgen.toml")).expect("cbindgen.toml parses");
    let header = cbindgen::Builder::new()
        .with_crate(capi)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header");
    let mut generated = Vec::new();
    header.write(&mut generated);
    let generated = String::from_utf8(generated).expect("UTF-8");
    // The FMI 2.0 part goes before the include guard's end.
    let guard_end = "#endif  /* WORMGEAR_H */";
    let at = generated.rfind(guard_end).expect("the include guard");
    let fresh = format!("{}{}\n{}", &generated[..at], fmi2_prototypes(root), &generated[at..]);
    let path = root.join("include/wormgear.h");
    if std::env::var_os("WORMGEAR_WRITE_HEADER").is_some() {
        std::fs::write(&path, &fresh).expect("writes include/wormgear.h");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == fresh,
        "include/wormgear.h is stale: regenerate it with `WORMGEAR_WRITE_HEADER=1 cargo test --release -p wormgear-capi --test header` and commit it"
    );
}
