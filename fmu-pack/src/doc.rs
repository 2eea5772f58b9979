//! `documentation/index.html`: the chapters of the book an FMU user needs (the FMU, Model
//! Exchange, the drivetrain: Markdown, rendered with pulldown-cmark) and the variable table.

use crate::error::Result;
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

/// The book's chapters an FMU user needs, in this order (paths under `docs/`).
pub const CHAPTERS: [&str; 3] = ["fmu.md", "model-exchange.md", "drivetrain.md"];

/// A chapter as the FMU's page shows it: one level down (its title a section of the page),
/// its figures as their captions (the archive holds no images), its links to other chapters
/// as plain text.
fn chapter(md: &str) -> String {
    let mut out = String::new();
    let mut fence = false;
    for line in md.lines() {
        if line.starts_with("```") {
            fence = !fence;
        }
        let line = if !fence && line.starts_with('#') {
            format!("#{line}")
        } else if !fence && line.starts_with("![") {
            let alt = line[2..].split("](").next().unwrap_or("");
            format!("*Figure: {alt}*")
        } else {
            line.to_string()
        };
        out.push_str(&line);
        out.push('\n');
    }
    out
}

/// The page from the chapters' Markdown (`chapters`: their texts, in [`CHAPTERS`]' order).
pub fn index_html(chapters: &[String]) -> Result<String> {
    let guide: String = chapters.iter().map(|c| markdown(&chapter(c))).collect();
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
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>WormGear FMU</title>\n<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 6px;font-size:90%}}pre{{background:#f4f4f4;padding:8px;overflow:auto}}</style>\n</head>\n<body>\n<h1>WormGear: worm-gear pair dynamics (FMI 2.0 and 3.0, Co-Simulation and Model Exchange)</h1>\n{guide}<h2>Variables</h2>\n{table}</body>\n</html>\n"
    ))
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_chapters_render_with_their_tables_and_code() {
        let md = "# The FMU\n\nText with `code` and **bold**.\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n```sh\n# a comment\nrun <this>\n```\n\n![a figure](img/x.png)\n";
        let html = super::index_html(&[md.to_string()]).unwrap();
        assert!(html.contains("<code>code</code>") && html.contains("<strong>bold</strong>"));
        assert!(html.contains("<td>1</td>") && html.contains("run &lt;this&gt;"));
        assert!(
            html.contains("<h2>The FMU</h2>"),
            "a chapter's title is a section of the page"
        );
        assert!(html.contains("# a comment"), "code is left alone");
        assert!(html.contains("Figure: a figure") && !html.contains("img/x.png"));
        assert!(html.contains("<code>mesh_force</code>"), "the variable table");
    }
}
