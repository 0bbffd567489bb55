//! The page's HTML: the answer, the study file and the run's metadata as
//! HTML; the tables, plots, sections and 3-D view as JSON that the page's
//! glue (`page.js`) draws with the vendored libraries (`vendor/`), all
//! inline, so the file opens from disk with no network.

use std::fmt::Write;

use super::Page;
use crate::error::{Error, Result};

const UPLOT_JS: &str = include_str!("vendor/uPlot.iife.min.js");
const UPLOT_CSS: &str = include_str!("vendor/uPlot.min.css");
const THREE_JS: &str = include_str!("vendor/three.min.js");
const PAGE_JS: &str = include_str!("page.js");
const PAGE_CSS: &str = include_str!("page.css");

/// Text for HTML.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A script's text made safe inside `<script>`: no `</script` can end it early.
fn script_text(s: &str) -> String {
    s.replace("</script", "<\\/script")
}

/// The whole page.
pub(crate) fn render(page: &Page) -> Result<String> {
    let data = serde_json::to_string(page).map_err(|e| Error::Internal(e.to_string()))?;
    // JSON inside <script>: `<` escaped so no tag can close it.
    let data = data.replace('<', "\\u003c");
    let mut h = String::with_capacity(data.len() + THREE_JS.len() + UPLOT_JS.len() + 16_384);
    let title = escape(&page.title);
    let _ = write!(
        h,
        "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data: blob:\">\n\
         <title>{title}: stewart report</title>\n<style>\n{UPLOT_CSS}\n{PAGE_CSS}\n</style>\n</head>\n<body>\n"
    );
    let _ = write!(
        h,
        "<header id=\"answer\">\n<h1>{title} <span class=\"kind\">{} study</span></h1>\n<p class=\"headline\" id=\"headline\">{}</p>\n",
        escape(&page.kind),
        escape(&page.answer.headline)
    );
    if !page.answer.figures.is_empty() {
        h.push_str("<table class=\"figures\" id=\"answer-figures\"><tbody>\n");
        for (k, v) in &page.answer.figures {
            let _ = writeln!(h, "<tr><th>{}</th><td>{}</td></tr>", escape(k), escape(v));
        }
        h.push_str("</tbody></table>\n");
    }
    h.push_str("</header>\n<nav id=\"toc\"></nav>\n");
    if !page.notes.is_empty() {
        h.push_str("<section id=\"notes\"><h2>Notes</h2><ul>\n");
        for n in &page.notes {
            let _ = writeln!(h, "<li>{}</li>", escape(n));
        }
        h.push_str("</ul></section>\n");
    }
    if !page.links.is_empty() {
        h.push_str("<section id=\"links\"><h2>The studies' pages</h2><ul>\n");
        for (name, href) in &page.links {
            let _ = writeln!(
                h,
                "<li><a href=\"{}\">{}</a></li>",
                escape(href),
                escape(name)
            );
        }
        h.push_str("</ul></section>\n");
    }
    h.push_str("<main id=\"main\"></main>\n<section id=\"about\">\n<h2>The run</h2>\n");
    let _ = writeln!(
        h,
        "<p>Results written by stewart {}; this page by stewart {} from the results directory alone (<code>stewart report DIR</code>).</p>",
        escape(&page.results_version),
        env!("CARGO_PKG_VERSION")
    );
    if !page.sources.is_empty() {
        h.push_str("<h3>Where each figure's table is</h3>\n<table class=\"sources\" id=\"sources\"><thead><tr><th>figure</th><th>table (in the results directory)</th></tr></thead><tbody>\n");
        for (f, file) in &page.sources {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td><code>{}</code></td></tr>",
                escape(f),
                escape(file)
            );
        }
        h.push_str("</tbody></table>\n");
    }
    if !page.study_yaml.is_empty() {
        let _ = writeln!(
            h,
            "<details open><summary>The study file</summary><pre id=\"study-file\">{}</pre></details>",
            escape(&page.study_yaml)
        );
    }
    if !page.run_json.is_empty() {
        let _ = writeln!(
            h,
            "<details><summary>run.json</summary><pre id=\"run-json\">{}</pre></details>",
            escape(&page.run_json)
        );
    }
    h.push_str("<p class=\"libs\">Plots: uPlot 1.6.32 (MIT). 3-D view: three.js 0.188.0 (MIT). Both inline.</p>\n</section>\n");
    let _ = write!(
        h,
        "<script type=\"application/json\" id=\"report-data\">{data}</script>\n<script>\n{}\n</script>\n<script>\n{}\n</script>\n<script>\n{}\n</script>\n</body>\n</html>\n",
        script_text(UPLOT_JS),
        script_text(THREE_JS),
        script_text(PAGE_JS)
    );
    Ok(h)
}
