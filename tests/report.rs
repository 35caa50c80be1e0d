//! End-to-end tests of `write_report` on synthetic run and batch directories.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use swarmsearch::report::synthetic::{SyntheticRun, write_synthetic_batch, write_synthetic_run};
use swarmsearch::report::{
    ReportError, curves, palette, paths_fig, prior_fig, replay, world_fig, write_report,
};

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("report-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Decodes a PNG, returning (width, height, RGB pixels).
fn decode_png(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    let px = buf[..info.buffer_size()]
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width, info.height, px)
}

/// A figure's PNG: its SVG's `size` at `PNG_SCALE` pixels a unit, and not blank.
fn assert_png(path: &Path, size: (u32, u32)) -> Vec<[u8; 3]> {
    let (w, h, px) = decode_png(path);
    let k = swarmsearch::report::raster::PNG_SCALE;
    assert_eq!((w, h), (size.0 * k, size.1 * k), "{}", path.display());
    let distinct: HashSet<[u8; 3]> = px.iter().copied().collect();
    assert!(distinct.len() > 2, "{} looks blank", path.display());
    px
}

fn distinct(px: &[[u8; 3]]) -> usize {
    px.iter().copied().collect::<HashSet<_>>().len()
}

/// A vector SVG: an <svg> document with drawn paths and balanced tags.
fn assert_vector_svg(path: &Path) {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(s.trim_start().starts_with("<svg"), "{}", path.display());
    assert!(s.trim_end().ends_with("</svg>"), "{}", path.display());
    assert!(
        s.contains("<path") || s.contains("<polyline"),
        "{} has no lines",
        path.display()
    );
    assert_eq!(
        s.matches('<').count(),
        s.matches('>').count(),
        "{}",
        path.display()
    );
}

/// An SVG with raster parts: base64 PNG <image>s under vector axes and text (not a PNG of the
/// whole figure in an SVG wrapper).
fn assert_layered_svg(path: &Path) {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(s.starts_with("<svg"), "{}", path.display());
    assert!(
        s.contains("<image") && s.contains("href=\"data:image/png;base64,"),
        "{}",
        path.display()
    );
    assert!(
        s.matches("<text").count() >= 10 && s.contains("<line") || s.contains("<polyline"),
        "{}: no vector axes and text",
        path.display()
    );
    assert!(
        s.find("<image").unwrap() < s.find("<text").unwrap(),
        "images lie under the text"
    );
}

/// The GIF decodes, has the stated size and 60-100 frames (or one per step when shorter).
fn assert_gif(path: &Path, steps: u32) {
    let bytes = std::fs::read(path).unwrap();
    let mut d = gif::DecodeOptions::new()
        .read_info(std::io::Cursor::new(bytes))
        .unwrap();
    assert_eq!((d.width() as u32, d.height() as u32), replay::SIZE);
    let mut n = 0;
    while d.read_next_frame().unwrap().is_some() {
        n += 1;
    }
    assert_eq!(n, replay::frame_steps(steps).len());
    assert!(
        (60..=100).contains(&n) || n == steps as usize + 1,
        "{n} frames"
    );
}

/// The HTML is self-contained: no external URL, no linked resources.
fn assert_self_contained(html: &str) {
    for bad in [
        "http://",
        "https://",
        "src=\"/",
        "<link",
        "<script src",
        "url(",
    ] {
        assert!(!html.contains(bad), "report.html contains {bad:?}");
    }
    for attr in ["src=\"", "href=\""] {
        for src in html.split(attr).skip(1) {
            assert!(
                src.starts_with("data:"),
                "non-data {attr}: {}",
                &src[..src.len().min(40)]
            );
        }
    }
}

fn uav_colour_present(px: &[[u8; 3]], u: usize) -> bool {
    let c = palette::category(u);
    px.contains(&[c.0, c.1, c.2])
}

#[test]
fn run_report_writes_every_figure() {
    let dir = scratch("run");
    let o = SyntheticRun::default();
    write_synthetic_run(&dir, &o).unwrap();
    let summary = write_report(&dir).unwrap();
    let world = swarmsearch::report::load::load_run(&dir).unwrap().world;
    let f = dir.join("figures");
    for name in ["world", "coverage", "captured", "obstacle_distance"] {
        let size = if name == "world" {
            world_fig::size(&world)
        } else {
            curves::SIZE
        };
        assert_png(&f.join(format!("{name}.png")), size);
        assert_vector_svg(&f.join(format!("{name}.svg")));
    }
    for name in ["prior", "prior_log"] {
        let px = assert_png(&f.join(format!("{name}.png")), prior_fig::size(2, &world));
        assert!(distinct(&px) > 50, "{name}: {} colours", distinct(&px));
        assert_layered_svg(&f.join(format!("{name}.svg")));
    }
    let px = assert_png(&f.join("paths.png"), paths_fig::size(1, &world));
    for u in 0..o.uavs {
        assert!(
            uav_colour_present(&px, u),
            "paths.png has no pixel of UAV {u}'s colour"
        );
    }
    assert_layered_svg(&f.join("paths.svg"));
    assert_gif(&f.join("replay.gif"), o.steps);
    assert_eq!(summary.figures.len(), 15);
    assert!(summary.figures.iter().all(|p| p.is_file()));
    let leftovers: Vec<_> = std::fs::read_dir(&f)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");

    let html = std::fs::read_to_string(&summary.html).unwrap();
    assert_eq!(summary.html, dir.join("report.html"));
    assert_self_contained(&html);
    assert!(html.contains("<table id=\"summary\">"));
    assert!(
        html.contains("44.7%") && html.contains("1639"),
        "paper single-run numbers"
    );
    for name in [
        "world",
        "prior",
        "prior_log",
        "paths",
        "coverage",
        "captured",
        "obstacle_distance",
        "replay",
    ] {
        assert!(
            html.contains(&format!("id=\"fig-{name}\"")),
            "figure {name} missing from html"
        );
    }
    // Each figure is embedded once, as SVG markup or as a PNG, whichever is smaller.
    let inline = html.matches("<svg").count();
    let pngs = html.matches("<img alt=\"").count();
    assert_eq!(inline + pngs, 7, "{inline} SVG and {pngs} PNG figures");
    for name in [
        "world",
        "coverage",
        "captured",
        "obstacle_distance",
        "prior",
        "prior_log",
        "paths",
    ] {
        let svg = std::fs::metadata(f.join(format!("{name}.svg")))
            .unwrap()
            .len();
        let png = std::fs::metadata(f.join(format!("{name}.png")))
            .unwrap()
            .len();
        let part = html.split(&format!("id=\"fig-{name}\">")).nth(1).unwrap();
        let as_svg = part.trim_start().starts_with("<svg");
        assert_eq!(
            as_svg,
            svg <= png.div_ceil(3) * 4,
            "{name}: svg {svg} B, png {png} B"
        );
    }
    assert!(html.contains("id=\"replay-slider\"") && html.contains("id=\"replay-play\""));
    let player = html.split("var FRAMES=[").nth(1).expect("frame array");
    let frames = player
        .split("];")
        .next()
        .unwrap()
        .matches("\"data:image/png;base64,")
        .count();
    assert_eq!(frames, replay::frame_steps(o.steps).len());
    assert!(
        html.contains("&lt;synthetic &amp; test&gt;"),
        "scenario is escaped into a <pre>"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn batch_report_has_batch_figures_and_comparisons() {
    let dir = scratch("batch");
    write_synthetic_batch(&dir, 5, &["mtpm", "tpm"]).unwrap();
    let summary = write_report(&dir).unwrap();
    let world = swarmsearch::report::load::load_run(&dir.join("example/mtpm"))
        .unwrap()
        .world;
    let f = dir.join("figures");
    for name in ["per_world", "differences"] {
        assert_png(
            &f.join(format!("{name}.png")),
            swarmsearch::report::batch_fig::SIZE,
        );
        assert_vector_svg(&f.join(format!("{name}.svg")));
    }
    let px = assert_png(&f.join("paths.png"), paths_fig::size(2, &world));
    for u in 0..4 {
        assert!(uav_colour_present(&px, u));
    }
    assert_png(&f.join("prior.png"), prior_fig::size(2, &world));
    assert_gif(&f.join("replay.gif"), 300);
    // The methods side by side; no captures over time: this runs.csv, as those written before
    // the column, has no capture_steps.
    assert_png(
        &f.join("methods.png"),
        swarmsearch::report::methods_fig::size(2),
    );
    assert_vector_svg(&f.join("methods.svg"));
    assert!(!f.join("captures_over_time.png").exists());
    assert_eq!(summary.figures.len(), 21);
    let html = std::fs::read_to_string(&summary.html).unwrap();
    assert_self_contained(&html);
    for needle in [
        "id=\"comparisons\"",
        "wilcoxon signed-rank (exact)",
        "0.031",
        "9.63",
        "43.3%",
        "39.1%",
        "world seeds: 0: 1000",
        "+14.6%",
        "+10.7%",
        " pp [",
        "one example world (seed 11)",
        "Figures 7 to 9 cover all 5 worlds",
        "Figure 9. Every method of the batch",
        "Figure 10. Replay",
    ] {
        assert!(html.contains(needle), "html lacks {needle:?}");
    }
    // Player frames are full-size PNGs, so the header line in them stays legible.
    let player = html
        .split("var FRAMES=[\"data:image/png;base64,")
        .nth(1)
        .unwrap();
    let first = player.split('"').next().unwrap();
    let bytes = base64::Engine::decode(&base64::engine::general_purpose::STANDARD, first).unwrap();
    let info = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    let (w, h) = (info.info().width, info.info().height);
    assert_eq!((w, h), replay::SMALL);
    assert_eq!(replay::SMALL, replay::SIZE);
    for name in ["per_world", "differences", "methods", "paths", "replay"] {
        assert!(html.contains(&format!("id=\"fig-{name}\"")));
    }
    assert!(!html.contains("fig-captures_over_time"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_batch_of_many_methods_leaves_out_the_per_world_figures() {
    let dir = scratch("many");
    let methods = [
        "mtpm",
        "tpm",
        "uniform",
        "mtpm+tour",
        "tpm+tour",
        "uniform+tour",
        "uniform+lawnmower",
    ];
    write_synthetic_batch(&dir, 3, &methods).unwrap();
    let summary = write_report(&dir).unwrap();
    let f = dir.join("figures");
    assert!(!f.join("per_world.png").exists() && !f.join("differences.svg").exists());
    let px = assert_png(
        &f.join("methods.png"),
        swarmsearch::report::methods_fig::size(methods.len()),
    );
    // Rows coloured by prior: mtpm's blue, tpm's orange and uniform's green dots.
    for c in [[0, 114, 178], [230, 159, 0], [0, 158, 115]] {
        assert!(px.contains(&c), "no dot of colour {c:?}");
    }
    let html = std::fs::read_to_string(&summary.html).unwrap();
    assert!(html.contains("Figure 7. Every method of the batch"));
    assert!(html.contains("Figure 7 covers all 3 worlds"));
    assert!(html.contains("Figure 8. Replay"));
    let svg = std::fs::read_to_string(f.join("methods.svg")).unwrap();
    // Every method names its row (the SVG sets each label on a line of its own).
    let lines: Vec<&str> = svg.lines().map(str::trim).collect();
    for m in methods {
        let baseline = format!("{m} (baseline)");
        assert!(
            lines.contains(&m) || lines.contains(&baseline.as_str()),
            "{m}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_steps_csv_is_named() {
    let dir = scratch("missing");
    write_synthetic_run(&dir, &SyntheticRun::default()).unwrap();
    std::fs::remove_file(dir.join("steps.csv")).unwrap();
    match write_report(&dir) {
        Err(ReportError::Missing { dir: d, what }) => {
            assert_eq!(d, dir);
            assert!(what.contains("steps.csv"), "{what}");
            assert!(!what.contains("tracks.csv"), "{what}");
        }
        other => panic!("expected Missing, got {other:?}"),
    }
    assert!(!dir.join("report.html").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn empty_dir_and_missing_example_are_named() {
    let dir = scratch("empty");
    let err = write_report(&dir).unwrap_err();
    assert!(
        matches!(&err, ReportError::Missing { what, .. } if what.contains("summary.json")),
        "{err}"
    );
    write_synthetic_batch(&dir, 3, &["mtpm", "tpm"]).unwrap();
    std::fs::remove_dir_all(dir.join("example/tpm")).unwrap();
    let err = write_report(&dir).unwrap_err();
    assert!(
        matches!(&err, ReportError::Missing { what, .. } if what.contains("example/tpm")),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn malformed_inputs_give_parse_errors() {
    let dir = scratch("parse");
    write_synthetic_run(&dir, &SyntheticRun::default()).unwrap();
    std::fs::write(dir.join("priors/tpm.f32"), [0u8; 12]).unwrap();
    let err = write_report(&dir).unwrap_err();
    assert!(
        matches!(&err, ReportError::Parse { file, .. } if file.ends_with("priors/tpm.f32")),
        "{err}"
    );
    write_synthetic_run(&dir, &SyntheticRun::default()).unwrap();
    std::fs::write(
        dir.join("tracks.csv"),
        "k,uav,x,y,mode\n0,0,1.5,1.5,searching\n1,0,2.5,1.5,flying\n",
    )
    .unwrap();
    match write_report(&dir).unwrap_err() {
        ReportError::Parse { file, line, .. } => {
            assert!(file.ends_with("tracks.csv"));
            assert_eq!(line, Some(3));
        }
        other => panic!("expected Parse, got {other:?}"),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn real_run_and_batch_get_every_figure() {
    let bin = env!("CARGO_BIN_EXE_swarmsearch");
    let t = tempfile::tempdir().unwrap();
    let run = t.path().join("run");
    let out = std::process::Command::new(bin)
        .args(["run", "small", "--out"])
        .arg(&run)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(run.join("report.html")).unwrap();
    for f in [
        "world",
        "prior",
        "paths",
        "coverage",
        "captured",
        "obstacle_distance",
        "replay",
    ] {
        assert!(
            run.join("figures").read_dir().unwrap().any(|e| e
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with(f)),
            "missing {f}"
        );
    }
    assert!(!html.contains("http://") && !html.contains("https://"));
    let batch = t.path().join("batch");
    let out = std::process::Command::new(bin)
        .args(["batch", "small", "--runs", "3", "--methods"])
        .args(["mtpm,tpm,uniform+lawnmower", "--out"])
        .arg(&batch)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "per_world.png",
        "differences.svg",
        "paths.png",
        "prior_log.png",
        "methods.png",
        "methods.svg",
        "captures_over_time.png",
        "captures_over_time.svg",
    ] {
        assert!(batch.join("figures").join(f).exists(), "missing {f}");
    }
    let html = std::fs::read_to_string(batch.join("report.html")).unwrap();
    for (id, n) in [("methods", 9), ("captures_over_time", 10), ("replay", 11)] {
        assert!(html.contains(&format!("id=\"fig-{id}\"")), "no {id}");
        assert!(html.contains(&format!("Figure {n}. ")), "no Figure {n}");
    }
    assert!(html.contains("methods.svg") && html.contains("captures_over_time.png"));
    // A directory without steps.csv is refused with exit 2, naming the file.
    std::fs::remove_file(run.join("steps.csv")).unwrap();
    let out = std::process::Command::new(bin)
        .arg("report")
        .arg(&run)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("steps.csv"));
}

/// Every file under `dir/figures` and `dir/report.html`, by name.
fn report_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir.join("figures"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    files.sort();
    files.push((
        "report.html".into(),
        std::fs::read(dir.join("report.html")).unwrap(),
    ));
    files
}

#[test]
fn report_bytes_do_not_depend_on_the_thread_count() {
    let dir = scratch("determinism");
    write_synthetic_batch(&dir, 4, &["mtpm", "tpm"]).unwrap();
    let render = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| write_report(&dir)).unwrap();
        report_files(&dir)
    };
    let one = render(1);
    assert_eq!(one.len(), 21 + 1);
    for threads in [1, 2, 5] {
        let again = render(threads);
        let names: Vec<&String> = again.iter().map(|f| &f.0).collect();
        assert_eq!(names, one.iter().map(|f| &f.0).collect::<Vec<_>>());
        for (a, b) in one.iter().zip(&again) {
            assert!(a.1 == b.1, "{} differs with {threads} threads", a.0);
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The pictures of the GIF, composited frame over frame as a viewer shows them, as RGB.
fn gif_pictures(path: &Path) -> Vec<Vec<u8>> {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = opts
        .read_info(std::io::Cursor::new(std::fs::read(path).unwrap()))
        .unwrap();
    let (w, h) = (d.width() as usize, d.height() as usize);
    let palette = d.global_palette().unwrap().to_vec();
    let mut canvas = vec![0u8; w * h];
    let mut pictures = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        assert_eq!(f.dispose, gif::DisposalMethod::Keep);
        let fw = f.width as usize;
        for (i, &c) in f.buffer.iter().enumerate() {
            if Some(c) != f.transparent {
                let (x, y) = (f.left as usize + i % fw, f.top as usize + i / fw);
                canvas[y * w + x] = c;
            }
        }
        let rgb = canvas
            .iter()
            .flat_map(|&c| palette[c as usize * 3..c as usize * 3 + 3].to_vec())
            .collect();
        pictures.push(rgb);
    }
    pictures
}

/// A PNG (any colour type) decoded to RGB.
fn png_rgb(bytes: &[u8]) -> Vec<u8> {
    let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
    dec.set_transformations(png::Transformations::EXPAND);
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    buf
}

#[test]
fn gif_shows_the_player_frames() {
    let dir = scratch("gif-frames");
    let o = SyntheticRun::default();
    write_synthetic_run(&dir, &o).unwrap();
    write_report(&dir).unwrap();
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    let player = html.split("var FRAMES=[").nth(1).unwrap();
    let frames: Vec<Vec<u8>> = player
        .split("];")
        .next()
        .unwrap()
        .split("\"data:image/png;base64,")
        .skip(1)
        .map(|s| {
            let b64 = s.split('"').next().unwrap();
            png_rgb(
                &base64::Engine::decode(&base64::engine::general_purpose::STANDARD, b64).unwrap(),
            )
        })
        .collect();
    let pictures = gif_pictures(&dir.join("figures/replay.gif"));
    assert_eq!(pictures.len(), frames.len());
    for (i, (p, f)) in pictures.iter().zip(&frames).enumerate() {
        assert!(p == f, "GIF frame {i} differs from the player frame");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Columns holding ink (darker than mid-gray) in rows `rows` of an RGB canvas.
fn ink_columns(c: &swarmsearch::report::output::Canvas, rows: std::ops::Range<u32>) -> Vec<u32> {
    let mut cols: Vec<u32> = Vec::new();
    for y in rows {
        for x in 0..c.w {
            let i = ((y * c.w + x) * 3) as usize;
            if c.buf[i..i + 3].iter().all(|v| *v < 128) {
                cols.push(x);
            }
        }
    }
    cols.sort_unstable();
    cols.dedup();
    cols
}

#[test]
fn figure_text_is_set_as_the_svg_sets_it() {
    // The PNGs had their own text, badly set ("obstade", "M TPM", "4·30"); they are now their
    // SVGs rasterised with the bundled font, so they show the same figure.
    use swarmsearch::report::raster::rasterise;
    let dir = scratch("text");
    write_synthetic_batch(&dir, 4, &["mtpm", "tpm"]).unwrap();
    write_report(&dir).unwrap();
    let f = dir.join("figures");
    for name in [
        "world",
        "coverage",
        "captured",
        "obstacle_distance",
        "per_world",
        "differences",
    ] {
        let svg = std::fs::read_to_string(f.join(format!("{name}.svg"))).unwrap();
        let (w, h, png) = decode_png(&f.join(format!("{name}.png")));
        // The PNG is at PNG_SCALE px a unit: "once" is that scale, "twice" twice it.
        let k = swarmsearch::report::raster::PNG_SCALE;
        let once = rasterise(&svg, k as f32, None).unwrap();
        assert_eq!((once.w, once.h), (w, h), "{name}");
        let same = png
            .iter()
            .zip(once.buf.chunks_exact(3))
            .all(|(a, b)| a[..] == b[..]);
        assert!(same, "{name}.png is not {name}.svg rasterised");

        // Rendered twice as large, the title's glyphs keep their advances: the ink spans twice
        // the width, gap for gap.
        let twice = rasterise(&svg, 2.0 * k as f32, None).unwrap();
        let (a, b) = (
            ink_columns(&once, 0..34 * k),
            ink_columns(&twice, 0..68 * k),
        );
        let span = |c: &[u32]| f64::from(c[c.len() - 1] - c[0]);
        let ratio = span(&b) / span(&a);
        assert!(
            (ratio - 2.0).abs() < 0.03,
            "{name}: title width ratio {ratio}"
        );
        let gaps = |c: &[u32]| -> Vec<f64> {
            c.windows(2)
                .filter(|p| p[1] - p[0] > 1)
                .map(|p| f64::from(p[0]))
                .collect()
        };
        let (ga, gb) = (gaps(&a), gaps(&b));
        assert!(ga.len() >= 8, "{name}: {} gaps in the title", ga.len());
        let kept = ga
            .iter()
            .filter(|g| gb.iter().any(|h| (h / 2.0 - **g).abs() <= 1.5))
            .count();
        assert!(
            kept * 10 >= ga.len() * 9,
            "{name}: {kept} of {} gaps kept",
            ga.len()
        );
    }
    // The figures with raster parts: outside their images, the PNG is the SVG rasterised too.
    for name in ["prior", "prior_log", "paths"] {
        let svg = std::fs::read_to_string(f.join(format!("{name}.svg"))).unwrap();
        let (w, _, png) = decode_png(&f.join(format!("{name}.png")));
        let k = swarmsearch::report::raster::PNG_SCALE;
        let once = rasterise(&svg, k as f32, None).unwrap();
        let title_rows = (w * 30 * k) as usize;
        let same = png[..title_rows]
            .iter()
            .zip(once.buf.chunks_exact(3))
            .all(|(a, b)| a[..] == b[..]);
        assert!(same, "{name}.png's title is not its SVG's");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
