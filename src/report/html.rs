//! The self-contained HTML page: summary tables, figures, replay player, scenario, seeds.

use std::fmt::Write;

use serde_json::Value;

use super::figures::{Embed, Figure};
use super::load::{BatchData, Input, RunData};
use super::output::b64;

/// The paper's Monte Carlo means (captured, coverage fraction) for MTPM and TPM.
const PAPER_BATCH: [(&str, f64, f64); 2] = [("mtpm", 9.63, 0.433), ("tpm", 8.4, 0.391)];
/// The paper's single run (steps, coverage, r_TPM, captured) for MTPM and TPM.
const PAPER_RUN: [(&str, u32, f64, f64, u32); 2] = [
    ("mtpm", 1639, 0.447, 0.973, 10),
    ("tpm", 1686, 0.414, 0.885, 9),
];

const CSS: &str = "body{font-family:'DejaVu Sans',Verdana,sans-serif;margin:2em auto;max-width:1100px;color:#222;padding:0 1em}\
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px 8px;text-align:right}\
th{background:#eee}td:first-child,th:first-child{text-align:left}figure{margin:2em 0}\
figure svg,figure img{max-width:100%;height:auto;border:1px solid #ddd}figcaption{font-size:0.95em;color:#333}\
pre{background:#f6f6f6;padding:1em;overflow:auto;max-height:30em;font-size:0.85em}.player button{margin-right:1em}";

const JS: &str = "(function(){var img=document.getElementById('replay-frame');if(!img)return;\
var s=document.getElementById('replay-slider'),b=document.getElementById('replay-play'),l=document.getElementById('replay-label');\
var i=0,t=null;function show(n){i=n;img.src=FRAMES[i];s.value=i;l.textContent='k = '+KS[i]+' ('+(KS[i]*STEP_S/60).toFixed(1)+' min)';}\
function tick(){show((i+1)%FRAMES.length);}\
b.onclick=function(){if(t){clearInterval(t);t=null;b.textContent='Play';}else{t=setInterval(tick,120);b.textContent='Pause';}};\
s.oninput=function(){show(parseInt(s.value,10));};show(0);})();";

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn num(v: Option<&Value>, digits: usize) -> String {
    match v {
        Some(Value::Number(n)) => match n.as_f64() {
            Some(f) if n.is_f64() => format!("{f:.digits$}"),
            _ => n.to_string(),
        },
        Some(Value::Null) | None => "–".into(),
        Some(Value::String(s)) => escape(s),
        Some(other) => escape(&other.to_string()),
    }
}

fn pct(v: Option<&Value>) -> String {
    v.and_then(Value::as_f64)
        .map_or("–".into(), |f| format!("{:.1}%", f * 100.0))
}

/// The whole page.
pub fn page(input: &Input, figs: &[Figure]) -> String {
    let (summary, kind) = match input {
        Input::Run(r) => (&r.summary, "run"),
        Input::Batch(b) => (&b.summary, "batch"),
    };
    let scenario_name = summary
        .pointer("/scenario_name")
        .or_else(|| summary.pointer("/scenario/name"))
        .and_then(Value::as_str)
        .unwrap_or("scenario");
    let mut h = String::new();
    let title = format!("swarmsearch {kind} report: {}", escape(scenario_name));
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{title}</title><style>{CSS}</style></head><body>\n<h1>{title}</h1>\n"
    );
    match input {
        Input::Run(r) => run_table(&mut h, r),
        Input::Batch(b) => batch_tables(&mut h, b),
    }
    h.push_str("<h2>Figures</h2>\n");
    for f in figs {
        figure(&mut h, f);
    }
    let scenario = summary.get("scenario").cloned().unwrap_or(Value::Null);
    let pretty = serde_json::to_string_pretty(&scenario).unwrap_or_default();
    let _ = write!(
        h,
        "<h2>Scenario as run</h2>\n<pre id=\"scenario\">{}</pre>\n",
        escape(&pretty)
    );
    provenance(&mut h, input);
    let _ = write!(h, "<script>{JS}</script>\n</body></html>\n");
    h
}

fn run_table(h: &mut String, r: &RunData) {
    let s = &r.summary;
    let g = |k: &str| s.get(k);
    let paper = PAPER_RUN.iter().find(|p| p.0 == r.method);
    h.push_str("<h2>Summary</h2>\n<table id=\"summary\"><tr><th>metric</th><th>this run</th><th>paper (single run)</th></tr>\n");
    let rows: Vec<(&str, String, String)> = vec![
        (
            "method",
            num(g("method"), 0),
            paper.map_or("–".into(), |p| p.0.to_uppercase()),
        ),
        (
            "steps k",
            num(g("steps"), 0),
            paper.map_or("–".into(), |p| p.1.to_string()),
        ),
        ("timed out", num(g("timed_out"), 0), String::new()),
        (
            "targets captured",
            format!("{} / {}", num(g("captured"), 0), num(g("targets"), 0)),
            paper.map_or("–".into(), |p| p.4.to_string()),
        ),
        (
            "coverage r_cov",
            pct(g("coverage")),
            paper.map_or("–".into(), |p| format!("{:.1}%", p.2 * 100.0)),
        ),
        (
            "TPM search rate r_TPM",
            pct(g("tpm_search_rate")),
            paper.map_or("–".into(), |p| format!("{:.1}%", p.3 * 100.0)),
        ),
        (
            "min distance to obstacle (cells)",
            num(g("min_obstacle_distance"), 2),
            String::new(),
        ),
        (
            "min distance between UAVs (cells)",
            num(g("min_uav_distance"), 2),
            String::new(),
        ),
        (
            "incursions inside R_safe",
            num(g("incursions"), 0),
            String::new(),
        ),
        (
            "UAVs landed / lost / total",
            format!(
                "{} / {} / {}",
                num(g("landed"), 0),
                num(g("lost"), 0),
                num(g("uavs"), 0)
            ),
            String::new(),
        ),
        (
            "moves by APF / roulette / fallback",
            format!(
                "{} / {} / {}",
                pct(g("apf_share")),
                pct(g("roulette_share")),
                pct(g("fallback_share"))
            ),
            String::new(),
        ),
        ("wall time (ms)", num(g("wall_ms"), 1), String::new()),
    ];
    for (k, v, p) in rows {
        let _ = writeln!(h, "<tr><td>{k}</td><td>{v}</td><td>{p}</td></tr>");
    }
    h.push_str("</table>\n");
}

fn mean_ci(node: Option<&Value>, as_pct: bool) -> String {
    let Some(n) = node else { return "–".into() };
    let f = |v: Option<&Value>| {
        v.and_then(Value::as_f64).map_or("–".into(), |x| {
            if as_pct {
                format!("{:.1}%", x * 100.0)
            } else {
                format!("{x:.2}")
            }
        })
    };
    let ci = n.get("ci95").and_then(Value::as_array);
    let ci = ci.map_or(String::new(), |a| {
        format!(" [{}, {}]", f(a.first()), f(a.get(1)))
    });
    format!("{}{ci}", f(n.get("mean")))
}

fn batch_tables(h: &mut String, b: &BatchData) {
    let s = &b.summary;
    let _ = write!(
        h,
        "<h2>Summary</h2>\n<p>{} runs per method, master seed {}, baseline {}. Means with 95% confidence intervals.</p>\n",
        num(s.get("runs"), 0),
        num(s.get("seed"), 0),
        escape(&b.baseline.to_uppercase())
    );
    h.push_str("<table id=\"summary\"><tr><th>method</th><th>captured</th><th>coverage</th><th>r_TPM</th><th>steps</th><th>landed</th><th>lost</th><th>incursions</th><th>paper captured</th><th>paper coverage</th></tr>\n");
    for m in &b.methods {
        let node = |k: &str| s.pointer(&format!("/methods/{m}/{k}"));
        let paper_node = s.pointer(&format!("/paper/{m}"));
        let builtin = PAPER_BATCH.iter().find(|p| p.0 == m);
        let pc = paper_node
            .and_then(|p| p.get("captured"))
            .and_then(Value::as_f64)
            .or(builtin.map(|p| p.1));
        let pv = paper_node
            .and_then(|p| p.get("coverage"))
            .and_then(Value::as_f64)
            .or(builtin.map(|p| p.2));
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&m.to_uppercase()),
            mean_ci(node("captured"), false),
            mean_ci(node("coverage"), true),
            mean_ci(node("tpm_search_rate"), true),
            mean_ci(node("steps"), false),
            mean_ci(node("landed"), false),
            mean_ci(node("lost"), false),
            mean_ci(node("incursions"), false),
            pc.map_or("–".into(), |v| format!("{v:.2}")),
            pv.map_or("–".into(), |v| format!("{:.1}%", v * 100.0)),
        );
    }
    h.push_str("</table>\n<h3>Paired comparison with the baseline</h3>\n<table id=\"comparisons\"><tr><th>method</th><th>metric</th><th>improvement</th><th>mean difference [95% CI]</th><th>p-value</th><th>test</th></tr>\n");
    if let Some(cmp) = s.get("comparisons").and_then(Value::as_object) {
        for (m, metrics) in cmp {
            for (k, c) in metrics.as_object().into_iter().flatten() {
                let ci = c.get("ci95").and_then(Value::as_array);
                let ci = ci.map_or(String::new(), |a| {
                    format!(" [{}, {}]", num(a.first(), 3), num(a.get(1), 3))
                });
                let _ = writeln!(
                    h,
                    "<tr><td>{} vs {}</td><td>{}</td><td>{}%</td><td>{}{ci}</td><td>{}</td><td>{}</td></tr>",
                    escape(&m.to_uppercase()),
                    escape(&b.baseline.to_uppercase()),
                    escape(k),
                    num(c.get("improvement_pct"), 1),
                    num(c.get("mean_diff"), 3),
                    num(c.get("p_value"), 4),
                    num(c.get("test"), 0),
                );
            }
        }
    }
    h.push_str("</table>\n<p>Paper (Monte Carlo, section 5): MTPM 9.63 targets captured, 43.3% coverage; TPM 8.4, 39.1%. \
Paper single run: MTPM k = 1639, coverage 44.7%, r_TPM 97.3%, 10 captured; TPM k = 1686, 41.4%, 88.5%, 9 captured.</p>\n");
}

fn figure(h: &mut String, f: &Figure) {
    let files: Vec<String> = f
        .files
        .iter()
        .filter_map(|p| p.file_name()?.to_str().map(str::to_string))
        .collect();
    let _ = writeln!(h, "<figure id=\"fig-{}\">", f.name);
    match &f.embed {
        Embed::Svg(svg) => h.push_str(&inline_svg(svg)),
        Embed::Png(png) => {
            let _ = write!(
                h,
                "<img alt=\"{}\" src=\"data:image/png;base64,{}\">",
                escape(&f.name),
                b64(png)
            );
        }
        Embed::Player(rep, step_s) => {
            let first = rep.frames.first().map(|p| b64(p)).unwrap_or_default();
            let _ = write!(
                h,
                "<div class=\"player\"><img id=\"replay-frame\" alt=\"replay\" width=\"300\" height=\"300\" src=\"data:image/png;base64,{first}\"><br>\
<button id=\"replay-play\" type=\"button\">Play</button><input id=\"replay-slider\" type=\"range\" min=\"0\" max=\"{}\" value=\"0\"> <span id=\"replay-label\"></span></div>\n<script>var STEP_S={step_s};var KS={:?};var FRAMES=[",
                rep.frames.len().saturating_sub(1),
                rep.ks
            );
            for (i, p) in rep.frames.iter().enumerate() {
                let sep = if i == 0 { "" } else { "," };
                let _ = write!(h, "{sep}\"data:image/png;base64,{}\"", b64(p));
            }
            h.push_str("];</script>");
        }
    }
    let _ = write!(
        h,
        "\n<figcaption>{} <small>(files: {})</small></figcaption></figure>\n",
        escape(&f.caption),
        escape(&files.join(", "))
    );
}

/// SVG markup ready to inline in HTML: no XML prolog, no namespace URL.
fn inline_svg(svg: &str) -> String {
    let start = svg.find("<svg").unwrap_or(0);
    svg[start..]
        .replace(" xmlns=\"http://www.w3.org/2000/svg\"", "")
        .replace(" xmlns:xlink=\"http://www.w3.org/1999/xlink\"", "")
}

fn provenance(h: &mut String, input: &Input) {
    h.push_str("<h2>Seeds and version</h2>\n<ul id=\"provenance\">");
    match input {
        Input::Run(r) => {
            let _ = write!(h, "<li>run seed: {}</li>", num(r.summary.get("seed"), 0));
            let _ = write!(
                h,
                "<li>simulator version: {}</li>",
                num(r.summary.get("version"), 0)
            );
        }
        Input::Batch(b) => {
            let _ = write!(
                h,
                "<li>batch master seed: {}</li>",
                num(b.summary.get("seed"), 0)
            );
            let mut seeds: Vec<(usize, String)> = b
                .rows
                .iter()
                .map(|r| (r.world, r.world_seed.clone()))
                .collect();
            seeds.sort();
            seeds.dedup();
            let list: Vec<String> = seeds
                .iter()
                .map(|(w, s)| format!("{w}: {}", escape(s)))
                .collect();
            let _ = write!(h, "<li>world seeds: {}</li>", list.join(", "));
            let version = b
                .summary
                .get("version")
                .or_else(|| b.examples.first().and_then(|e| e.summary.get("version")));
            let _ = write!(h, "<li>simulator version: {}</li>", num(version, 0));
        }
    }
    let _ = writeln!(
        h,
        "<li>report module version: {}</li></ul>",
        env!("CARGO_PKG_VERSION")
    );
}
