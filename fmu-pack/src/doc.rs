//! `documentation/index.html`: the README's "User guide" section and the variable table.
//! A small Markdown subset is converted (headings, paragraphs, lists, code blocks, tables,
//! inline code); anything else is shown as text, escaped.

use wormgear::fmi::variables::variables;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// Inline Markdown: `code` and **bold**.
fn inline(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in esc(s).split('`').enumerate() {
        if i % 2 == 1 {
            out.push_str(&format!("<code>{part}</code>"));
        } else {
            let mut bold = false;
            for (j, seg) in part.split("**").enumerate() {
                if j > 0 {
                    out.push_str(if bold { "</b>" } else { "<b>" });
                    bold = !bold;
                }
                out.push_str(seg);
            }
            if bold {
                out.push_str("</b>");
            }
        }
    }
    out
}

fn markdown(md: &str) -> String {
    let mut html = String::new();
    let mut lines = md.lines().peekable();
    while let Some(line) = lines.next() {
        let t = line.trim_end();
        if t.starts_with("```") {
            html.push_str("<pre><code>");
            for l in lines.by_ref() {
                if l.trim_start().starts_with("```") {
                    break;
                }
                html.push_str(&esc(l));
                html.push('\n');
            }
            html.push_str("</code></pre>\n");
        } else if let Some(h) = t.strip_prefix("#### ") {
            html.push_str(&format!("<h4>{}</h4>\n", inline(h)));
        } else if let Some(h) = t.strip_prefix("### ") {
            html.push_str(&format!("<h3>{}</h3>\n", inline(h)));
        } else if let Some(h) = t.strip_prefix("## ") {
            html.push_str(&format!("<h2>{}</h2>\n", inline(h)));
        } else if t.starts_with('|') {
            html.push_str("<table>\n");
            let mut row = Some(t.to_string());
            let mut header = true;
            while let Some(r) = row {
                let cells: Vec<&str> = r.trim_matches('|').split('|').map(str::trim).collect();
                if !cells.iter().all(|c| c.chars().all(|ch| ch == '-' || ch == ':')) {
                    let tag = if header { "th" } else { "td" };
                    html.push_str("<tr>");
                    for c in cells {
                        html.push_str(&format!("<{tag}>{}</{tag}>", inline(c)));
                    }
                    html.push_str("</tr>\n");
                    header = false;
                }
                row = lines
                    .next_if(|l| l.trim_start().starts_with('|'))
                    .map(|l| l.trim().to_string());
            }
            html.push_str("</table>\n");
        } else if t.trim_start().starts_with("- ") {
            html.push_str("<ul>\n");
            let mut item = t.trim_start()[2..].to_string();
            loop {
                match lines.peek() {
                    Some(l) if l.trim_start().starts_with("- ") => {
                        html.push_str(&format!("<li>{}</li>\n", inline(&item)));
                        item = l.trim_start()[2..].to_string();
                        lines.next();
                    }
                    Some(l) if !l.trim().is_empty() && l.starts_with("  ") => {
                        item.push(' ');
                        item.push_str(l.trim());
                        lines.next();
                    }
                    _ => break,
                }
            }
            html.push_str(&format!("<li>{}</li>\n</ul>\n", inline(&item)));
        } else if !t.trim().is_empty() {
            let mut para = t.trim().to_string();
            while let Some(l) = lines.next_if(|l| {
                let s = l.trim();
                !s.is_empty()
                    && !s.starts_with('#')
                    && !s.starts_with('|')
                    && !s.starts_with("```")
                    && !s.starts_with("- ")
            }) {
                para.push(' ');
                para.push_str(l.trim());
            }
            html.push_str(&format!("<p>{}</p>\n", inline(&para)));
        }
    }
    html
}

/// The README's `## User guide` section, up to the next `## ` heading.
fn user_guide(readme: &str) -> Result<&str, String> {
    let start = readme
        .find("\n## User guide")
        .ok_or("README.md has no `## User guide` section")?;
    let body = &readme[start + 1..];
    let end = body[3..].find("\n## ").map_or(body.len(), |i| i + 3);
    Ok(&body[..end])
}

pub fn index_html(readme: &str) -> Result<String, String> {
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
