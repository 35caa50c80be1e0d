//! The self-contained HTML page: summary tables, figures, replay player, scenario, seeds.

use std::fmt::Write;

use serde_json::Value;

use super::figures::{Embed, Figure};
use super::load::{BatchData, Input, RunData};
use super::output::b64;

pub(super) const CSS: &str = "body{font-family:'DejaVu Sans',Verdana,sans-serif;margin:2em auto;max-width:1280px;color:#222;padding:0 1em}\
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px 7px;text-align:right}\
th{background:#eee}td:first-child,th:first-child{text-align:left}figure{margin:2em 0}\
figure svg,figure img{max-width:100%;height:auto;border:1px solid #ddd}figcaption{font-size:0.95em;color:#333}\
pre{background:#f6f6f6;padding:1em;overflow:auto;max-height:30em;font-size:0.85em}td{white-space:nowrap}td.test{white-space:normal;text-align:left;font-size:0.85em;max-width:22em}small.ci{color:#555}.paper{background:#fff8e6}th.group{text-align:left;background:#dde6f0}.player img{width:500px;max-width:100%;height:auto;image-rendering:pixelated;border:1px solid #ddd}.player button{margin-right:1em;min-width:5em}.player input{width:360px;vertical-align:middle}";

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
    if let Input::Batch(b) = input {
        example_note(&mut h, b, figs);
    }
    for f in figs {
        figure(&mut h, f);
    }
    let scenario = summary.get("scenario").cloned().unwrap_or(Value::Null);
    let pretty = serde_json::to_string_pretty(&scenario).unwrap_or_default();
    let _ = writeln!(h, "<h2>Scenario as run</h2>");
    if let Input::Batch(b) = input {
        let _ = writeln!(
            h,
            "<p>Methods run on every world: {} (baseline {}); the scenario's own <code>method</code> \
             and <code>seed</code> fields are not used by a batch, whose worlds take their seeds \
             from the batch seed.</p>",
            escape(&b.methods.join(", ")),
            escape(&b.baseline)
        );
    }
    let _ = writeln!(h, "<pre id=\"scenario\">{}</pre>", escape(&pretty));
    provenance(&mut h, input);
    let _ = write!(h, "<script>{JS}</script>\n</body></html>\n");
    h
}

fn run_table(h: &mut String, r: &RunData) {
    let s = &r.summary;
    let g = |k: &str| s.get(k);
    // The paper's single run: in summary.json only for the paper's own setup.
    let paper = s.get("paper").filter(|p| p.is_object());
    let pg = |k: &str| paper.and_then(|p| p.get(k));
    h.push_str("<h2>Summary</h2>\n<table id=\"summary\"><tr><th>metric</th><th>this run</th>");
    if paper.is_some() {
        h.push_str("<th class=\"paper\">paper (single run)</th>");
    }
    h.push_str("</tr>\n");
    let rows: Vec<(&str, String, String)> = vec![
        ("method", num(g("method"), 0), r.method.clone()),
        ("steps k", num(g("steps"), 0), num(pg("steps"), 0)),
        ("timed out", num(g("timed_out"), 0), String::new()),
        (
            "targets captured",
            format!("{} / {}", num(g("captured"), 0), num(g("targets"), 0)),
            num(pg("captured"), 0),
        ),
        ("coverage r_cov", pct(g("coverage")), pct(pg("coverage"))),
        (
            "TPM search rate r_TPM",
            pct(g("tpm_search_rate")),
            pct(pg("tpm_search_rate")),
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
        let _ = write!(h, "<tr><td>{k}</td><td>{v}</td>");
        if paper.is_some() {
            let _ = write!(h, "<td class=\"paper\">{p}</td>");
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n");
}

/// Batch metrics in display order: key, label, shown as a percentage, decimals.
const BATCH_METRICS: [(&str, &str, bool, usize); 10] = [
    ("captured", "targets captured", false, 2),
    ("coverage", "coverage r_cov", true, 1),
    ("tpm_search_rate", "TPM search rate r_TPM", true, 1),
    ("steps", "steps k", false, 0),
    (
        "min_obstacle_distance",
        "min distance to obstacle (cells)",
        false,
        2,
    ),
    ("incursions", "incursions inside R_safe", false, 2),
    ("landed", "UAVs landed", false, 2),
    ("lost", "UAVs lost", false, 2),
    (
        "separation_violations",
        "separation violations (steps)",
        false,
        2,
    ),
    ("last_capture_step", "step k of the last capture", false, 0),
];

/// Display label, percentage flag and decimals of a batch metric.
fn metric_info(key: &str) -> (String, bool, usize) {
    BATCH_METRICS
        .iter()
        .find(|m| m.0 == key)
        .map_or((key.replace('_', " "), false, 3), |m| {
            (m.1.to_string(), m.2, m.3)
        })
}

/// A mean with its 95% CI under it, e.g. `4.33` / `[2.75, 5.91]`, or `n = 1` where there is
/// no interval.
fn mean_ci(node: Option<&Value>, as_pct: bool, digits: usize) -> String {
    let Some(n) = node else { return "–".into() };
    let f = |v: Option<&Value>| {
        v.and_then(Value::as_f64).map_or("–".into(), |x| {
            if as_pct {
                format!("{:.1}%", x * 100.0)
            } else {
                format!("{x:.digits$}")
            }
        })
    };
    let ci = n
        .get("ci95")
        .and_then(Value::as_array)
        .filter(|a| a.iter().all(Value::is_number));
    let ci = match ci {
        Some(a) => format!(
            "<br><small class=\"ci\">[{}, {}]</small>",
            f(a.first()),
            f(a.get(1))
        ),
        None => format!("<br><small class=\"ci\">n = {}</small>", num(n.get("n"), 0)),
    };
    format!("{}{ci}", f(n.get("mean")))
}

/// The paper's Monte Carlo means of `method`, as the summary holds them (only for a batch of
/// the paper's setup).
fn paper_batch(s: &Value, method: &str) -> (Option<f64>, Option<f64>) {
    let node = s.pointer(&format!("/paper/{method}"));
    let get = |k: &str| node.and_then(|p| p.get(k)).and_then(Value::as_f64);
    (get("captured"), get("coverage"))
}

/// Whether the summary holds the paper's numbers.
fn has_paper(s: &Value) -> bool {
    s.get("paper")
        .and_then(Value::as_object)
        .is_some_and(|p| !p.is_empty())
}

/// A p-value as the terminal prints it: `< 0.001` below that.
fn p_value(v: Option<&Value>) -> String {
    match v.and_then(Value::as_f64) {
        Some(p) => escape(&crate::experiment::aggregate::format_p(p)),
        None => "–".into(),
    }
}

/// ", shard 1 of 3 of a batch of 6 worlds (...)" for a shard's directory, else nothing.
fn shard_note(s: &Value) -> String {
    let shard = s.get("shard").filter(|v| !v.is_null());
    match shard {
        Some(sh) => format!(
            ", <strong>shard {} of {}</strong> of a batch of {} worlds (its statistics cover \
             these worlds only; <code>swarmsearch merge</code> combines the shards into the \
             whole batch)",
            num(sh.get("index"), 0),
            num(sh.get("count"), 0),
            num(s.get("batch_runs"), 0)
        ),
        None => String::new(),
    }
}

/// ("master seed", "7"), or for a batch pooling several base seeds ("base seeds", "11, 4242
/// (30 worlds each)").
fn seeds_note(s: &Value) -> (&'static str, String) {
    match s
        .get("seeds")
        .and_then(Value::as_array)
        .filter(|v| v.len() > 1)
    {
        Some(seeds) => {
            let list: Vec<String> = seeds.iter().map(|v| num(Some(v), 0)).collect();
            let each = s
                .get("batch_runs")
                .and_then(Value::as_u64)
                .map_or_else(|| "–".into(), |n| (n / seeds.len() as u64).to_string());
            (
                "base seeds",
                format!("{} ({each} worlds each)", list.join(", ")),
            )
        }
        None => ("master seed", num(s.get("seed"), 0)),
    }
}

fn batch_tables(h: &mut String, b: &BatchData) {
    let s = &b.summary;
    let paper = has_paper(s);
    let _ = write!(
        h,
        "<h2>Summary</h2>\n<p>{} runs (worlds) per method{}, {}, baseline {}. Means with \
95% Student t intervals in brackets, clipped to each metric's range (r_cov and r_TPM within [0, 100%], \
counts at least 0, captured at most the targets); <em>n</em> where there are too few worlds for one{}.</p>\n",
        num(s.get("runs"), 0),
        shard_note(s),
        {
            let (what, seeds) = seeds_note(s);
            format!("{what} {seeds}")
        },
        escape(&b.baseline),
        if paper {
            "; the paper's Monte Carlo means (section 5) beside them"
        } else {
            ""
        }
    );
    if let Some(note) = s.pointer("/explicit_world/note").and_then(Value::as_str) {
        let _ = writeln!(
            h,
            "<p id=\"explicit-world\"><strong>One world, many runs:</strong> {}</p>",
            escape(note)
        );
    }
    let pcol = |label: &str| {
        if paper {
            format!("<th class=\"paper\">{label}</th>")
        } else {
            String::new()
        }
    };
    let _ = writeln!(
        h,
        "<table id=\"summary\"><tr><th>method</th><th>targets captured</th>{}<th>coverage r_cov</th>{}\
<th>r_TPM</th><th>steps k</th><th>min obstacle distance (cells)</th><th>landed</th><th>lost</th><th>incursions</th></tr>",
        pcol("paper captured"),
        pcol("paper coverage")
    );
    for m in &b.methods {
        let node = |k: &str| s.pointer(&format!("/methods/{m}/{k}"));
        let cell = |k: &str| {
            let (_, pct, digits) = metric_info(k);
            mean_ci(node(k), pct, digits)
        };
        let (pc, pv) = paper_batch(s, m);
        let pcell = |v: String| {
            if paper {
                format!("<td class=\"paper\">{v}</td>")
            } else {
                String::new()
            }
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td>{}<td>{}</td>{}<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(m),
            cell("captured"),
            pcell(pc.map_or("–".into(), |v| format!("{v:.2}"))),
            cell("coverage"),
            pcell(pv.map_or("–".into(), |v| format!("{:.1}%", v * 100.0))),
            cell("tpm_search_rate"),
            cell("steps"),
            cell("min_obstacle_distance"),
            cell("landed"),
            cell("lost"),
            cell("incursions"),
        );
    }
    let _ = writeln!(
        h,
        "</table>\n<h3>Paired comparison with the baseline</h3>\n<p>Per-world differences (method minus baseline) over the same worlds; \
differences of r_cov and r_TPM in percentage points (pp), their intervals clipped to the range a difference can have. \
Improvement is the relative change of the mean (n/a when the baseline's mean is 0){}.</p>\n<table id=\"comparisons\">",
        if paper {
            "; the paper's figure is computed from its means"
        } else {
            ""
        }
    );
    let (bc, bv) = paper_batch(s, &b.baseline);
    let columns = if paper { 7 } else { 6 };
    if let Some(cmp) = s.get("comparisons").and_then(Value::as_object) {
        for (m, metrics) in cmp {
            let _ = writeln!(
                h,
                "<tr><th colspan=\"{columns}\" class=\"group\">{} vs {}</th></tr>\n<tr><th>metric</th><th>mean difference [95% CI]</th><th>improvement</th>\
{}<th>p-value</th><th>ahead / tied / behind</th><th>test</th></tr>",
                escape(m),
                escape(&b.baseline),
                pcol("paper"),
            );
            let Some(metrics) = metrics.as_object() else {
                continue;
            };
            let (mc, mv) = paper_batch(s, m);
            let mut keys: Vec<&String> = metrics.keys().collect();
            let rank = |k: &str| {
                BATCH_METRICS
                    .iter()
                    .position(|x| x.0 == k)
                    .unwrap_or(usize::MAX)
            };
            keys.sort_by_key(|k| (rank(k), k.as_str()));
            for k in keys {
                let c = &metrics[k.as_str()];
                let (label, pct, digits) = metric_info(k);
                let scale = if pct { 100.0 } else { 1.0 };
                // A difference of steps to one decimal, of counts to one more than their means.
                let (digits, unit) = if pct {
                    (2, " pp")
                } else if digits == 0 {
                    (1, "")
                } else {
                    (digits + 1, "")
                };
                let f = |v: Option<&Value>| {
                    v.and_then(Value::as_f64)
                        .map_or("–".into(), |x| format!("{:+.digits$}", x * scale))
                };
                let ci = c
                    .get("ci95")
                    .and_then(Value::as_array)
                    .filter(|a| a.iter().all(Value::is_number));
                let ci = ci.map_or(String::new(), |a| {
                    format!(" [{}, {}]", f(a.first()), f(a.get(1)))
                });
                let improvement = c
                    .get("improvement_pct")
                    .and_then(Value::as_f64)
                    .map_or("n/a".into(), |v| format!("{v:+.1}%"));
                let reference = match k.as_str() {
                    "captured" => rel(mc, bc),
                    "coverage" => rel(mv, bv),
                    _ => String::new(),
                };
                let wtl =
                    c.get("wins_ties_losses")
                        .and_then(Value::as_array)
                        .map_or("–".into(), |a| {
                            a.iter()
                                .map(|v| num(Some(v), 0))
                                .collect::<Vec<_>>()
                                .join(" / ")
                        });
                let reference = if paper {
                    format!("<td class=\"paper\">{reference}</td>")
                } else {
                    String::new()
                };
                let _ = writeln!(
                    h,
                    "<tr><td>{}</td><td>{}{unit}{ci}</td><td>{improvement}</td>{reference}<td>{}</td><td>{wtl}</td><td class=\"test\">{}</td></tr>",
                    escape(&label),
                    f(c.get("mean_diff")),
                    p_value(c.get("p_value")),
                    num(c.get("test"), 0),
                );
            }
        }
    }
    h.push_str("</table>\n");
    if paper {
        h.push_str("<p>Paper (Monte Carlo, section 5): MTPM 9.63 targets captured, 43.3% coverage; TPM 8.4, 39.1%. \
Paper single run: MTPM k = 1639, coverage 44.7%, r_TPM 97.3%, 10 captured; TPM k = 1686, 41.4%, 88.5%, 9 captured.</p>\n");
    }
}

/// The figures drawn from all of a batch's worlds.
const BATCH_FIGURES: [&str; 4] = ["per_world", "differences", "methods", "captures_over_time"];

/// Which world the example runs (Figures 1-6 and the replay) come from.
fn example_note(h: &mut String, b: &BatchData, figs: &[Figure]) {
    if b.examples.is_empty() {
        let _ = writeln!(
            h,
            "<p>This batch kept no example run (a batch of the benchmark suite: <code>bench</code> \
             keeps none), so there are no maps, curves or replay: the figures cover all {} worlds.</p>",
            num(b.summary.get("runs"), 0)
        );
        return;
    }
    let seed = b
        .examples
        .first()
        .and_then(|e| e.summary.get("seed"))
        .map(|v| num(Some(v), 0));
    let world = seed
        .as_ref()
        .and_then(|s| b.rows.iter().find(|r| r.world_seed == *s))
        .map(|r| format!("world {}, ", r.world));
    // The batch's own figures follow Figures 1-6 (the map and curve figures).
    let batch_figs = figs
        .iter()
        .filter(|f| BATCH_FIGURES.contains(&f.name.as_str()))
        .count();
    let all = match batch_figs {
        0 => String::new(),
        1 => "; Figure 7 covers".into(),
        n => format!("; Figures 7 to {} cover", 6 + n),
    };
    let _ = writeln!(
        h,
        "<p>Figures 1 to 6 and the replay show one example world ({}seed {}) flown by every method{all}{}.</p>",
        world.unwrap_or_default(),
        seed.unwrap_or_else(|| "–".into()),
        if batch_figs == 0 {
            String::new()
        } else {
            format!(" all {} worlds", num(b.summary.get("runs"), 0))
        }
    );
}

/// Relative change of `a` over `b` in percent, e.g. `+14.6%`.
fn rel(a: Option<f64>, b: Option<f64>) -> String {
    match (a, b) {
        (Some(a), Some(b)) if b != 0.0 => format!("{:+.1}%", (a / b - 1.0) * 100.0),
        _ => String::new(),
    }
}

pub(super) fn figure(h: &mut String, f: &Figure) {
    let files: Vec<String> = f
        .files
        .iter()
        .filter_map(|f| f.path.file_name()?.to_str().map(str::to_string))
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
                "<div class=\"player\"><img id=\"replay-frame\" alt=\"replay\" width=\"{}\" height=\"{}\" src=\"data:image/png;base64,{first}\"><br>\
<button id=\"replay-play\" type=\"button\">Play</button><input id=\"replay-slider\" type=\"range\" min=\"0\" max=\"{}\" value=\"0\"> <span id=\"replay-label\"></span></div>\n<script>var STEP_S={step_s};var KS={:?};var FRAMES=[",
                rep.size.0,
                rep.size.1,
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
            let (what, seeds) = seeds_note(&b.summary);
            let _ = write!(h, "<li>batch {what}: {seeds}</li>");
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
