//! `documentation/index.html`: the README's "User guide" section (Markdown, rendered with
//! pulldown-cmark) and the variable table.

use crate::error::{PackError, Result};
use pulldown_cmark::{Options, Parser, html};
use wormgear::fmu::variables::variables;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

fn markdown(md: &str) -> String {
    let mut out = String::new();
    html::push_html(&mut out, Parser::new_ext(md, Options::ENABLE_TABLES));
    out
}

/// The README's `## User guide` section, up to the next `## ` heading.
fn user_guide(readme: &str) -> Result<&str> {
    let start = readme.find("\n## User guide").ok_or(PackError::NoUserGuide)?;
    let body = &readme[start + 1..];
    let end = body[3..].find("\n## ").map_or(body.len(), |i| i + 3);
    Ok(&body[..end])
}

pub fn index_html(readme: &str) -> Result<String> {
    let guide = markdown(user_guide(readme)?);
    let mut table = String::from(
        "<table>\n<tr><th>name</th><th>value reference</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th><th>description</th></tr>\n",
    );
    for v in variables() {
        table.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            esc(&v.name),
            v.value_reference,
            v.causality.as_str(),
            v.variability.as_str(),
            v.kind.xml_element(),
            v.unit.unwrap_or("1"),
            v.start.map(|s| format!("{s}")).unwrap_or_default(),
            esc(&v.description)
        ));
    }
    table.push_str("</table>\n");
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>WormGear FMU</title>\n<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px;font-size:90%}}pre{{background:#f4f4f4;padding:8px;overflow:auto}}</style>\n</head>\n<body>\n<h1>WormGear: worm-gear pair dynamics (FMI 2.0 Co-Simulation)</h1>\n{guide}<h2>Variables</h2>\n{table}</body>\n</html>\n"
    ))
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_user_guide_renders_with_its_tables_and_code() {
        let readme = "# x\n\n## User guide\n\nText with `code` and **bold**.\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n```sh\nrun <this>\n```\n\n## Next\n\nnot included\n";
        let html = super::index_html(readme).unwrap();
        assert!(html.contains("<code>code</code>") && html.contains("<strong>bold</strong>"));
        assert!(html.contains("<td>1</td>") && html.contains("run &lt;this&gt;"));
        assert!(!html.contains("not included"));
        assert!(html.contains("<code>mesh_force</code>"), "the variable table");
    }
}
