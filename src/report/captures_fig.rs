//! Captures over time: for each method, the mean number of targets captured by step k over the
//! batch's worlds (from `runs.csv`'s `capture_steps`), k from 0 to the longest mission.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::OrRender;
use super::load::BatchData;
use super::mapchart::{font, tick};
use super::methods_fig::{FEW_METHODS, colours, split};

/// One method's curve: name, colour, and its staircase (step, mean captured) points.
struct Line {
    name: String,
    colour: RGBColor,
    points: Vec<(f64, f64)>,
}

/// The staircase of the mean number captured by step k over `worlds` (each a run's capture
/// steps), from k = 0 to `kmax`.
pub fn mean_captured(worlds: &[&[u32]], kmax: u32) -> Vec<(f64, f64)> {
    let n = worlds.len().max(1) as f64;
    let mut all: Vec<u32> = worlds.iter().flat_map(|w| w.iter().copied()).collect();
    all.sort_unstable();
    let mut points = vec![(0.0, 0.0)];
    let mut count = 0usize;
    let mut i = 0;
    while i < all.len() {
        let k = all[i];
        while i < all.len() && all[i] == k {
            i += 1;
        }
        let before = count as f64 / n;
        count = i;
        let after = count as f64 / n;
        if k == 0 {
            points[0].1 = after;
        } else {
            points.push((f64::from(k), before));
            points.push((f64::from(k), after));
        }
    }
    let last = points.last().map_or(0.0, |p| p.1);
    points.push((f64::from(kmax.max(1)), last));
    points
}

/// The panels: one of every method for a few methods, else one per planner (in order of first
/// appearance), each titled and holding its methods' indices.
fn groups(methods: &[String]) -> Vec<(String, Vec<usize>)> {
    if methods.len() <= FEW_METHODS {
        return vec![(String::new(), (0..methods.len()).collect())];
    }
    let mut out: Vec<(String, Vec<usize>)> = Vec::new();
    for (i, m) in methods.iter().enumerate() {
        let planner = split(m).1;
        match out.iter_mut().find(|g| g.0 == planner) {
            Some(g) => g.1.push(i),
            None => out.push((planner.to_string(), vec![i])),
        }
    }
    out
}

/// Panel columns and rows for `panels` panels.
fn grid(panels: usize) -> (usize, usize) {
    let cols = match panels {
        0 | 1 => 1,
        2 | 4 => 2,
        _ => 3,
    };
    (cols, panels.max(1).div_ceil(cols))
}

/// Size of the figure for `methods` (px).
pub fn size(methods: &[String]) -> (u32, u32) {
    let (cols, rows) = grid(groups(methods).len());
    if cols == 1 {
        return (900, 560);
    }
    (if cols == 2 { 1000 } else { 1200 }, 40 + 380 * rows as u32)
}

/// The figure, or an error when the batch has no capture steps (check
/// [`BatchData::capture_steps`] first).
pub fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    batch: &BatchData,
) -> Result<(), String> {
    let steps = batch
        .capture_steps()
        .ok_or("runs.csv has no capture_steps for every run")?;
    root.fill(&WHITE).rd()?;
    let kmax = batch.rows.iter().map(|r| r.steps).fold(1.0, f64::max) as u32;
    let colours = colours(&batch.methods);
    let lines: Vec<Line> = batch
        .methods
        .iter()
        .zip(&steps)
        .zip(&colours)
        .map(|((m, worlds), &colour)| Line {
            name: if *m == batch.baseline {
                format!("{m} (baseline)")
            } else {
                m.clone()
            },
            colour,
            points: mean_captured(worlds, kmax),
        })
        .collect();
    let top = lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1))
        .fold(0.0, f64::max);
    let groups = groups(&batch.methods);
    let base = batch.methods.iter().position(|m| *m == batch.baseline);
    let (cols, rows) = grid(groups.len());
    let worlds = steps.first().map_or(0, Vec::len);
    let body = if cols == 1 {
        root.clone()
    } else {
        let (head, body) = root.split_vertically(40);
        let title =
            format!("Mean targets captured by step k over {worlds} worlds, one panel per planner");
        head.titled(&title, font(18.0)).rd()?;
        body
    };
    // One y axis for every panel, with room above the highest curve for the largest legend (a
    // line per method, and the baseline's in the panels it is not part of).
    let legend_rows = groups
        .iter()
        .map(|g| g.1.len() + usize::from(base.is_some_and(|b| !g.1.contains(&b))))
        .max()
        .unwrap_or(1);
    let y_hi = (top * (1.1 + 0.09 * legend_rows as f64)).max(1.0);
    let panels = body.split_evenly((rows, cols));
    for ((planner, members), area) in groups.iter().zip(&panels) {
        let title = if cols == 1 {
            format!("Mean targets captured by step k over {worlds} worlds")
        } else {
            format!("planner {planner}")
        };
        let mut chart = ChartBuilder::on(area)
            .caption(title, font(if cols == 1 { 18.0 } else { 16.0 }))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..f64::from(kmax), 0.0..y_hi)
            .rd()?;
        chart
            .configure_mesh()
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.1))
            .x_labels(6)
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .x_desc("step k")
            .y_desc("mean targets captured")
            .label_style(font(13.0))
            .axis_desc_style(font(14.0))
            .draw()
            .rd()?;
        // The baseline, dashed grey, in the panels it is not part of.
        if let Some(b) = base.filter(|b| !members.contains(b)) {
            let l = &lines[b];
            chart
                .draw_series(DashedLineSeries::new(
                    l.points.clone(),
                    7,
                    4,
                    BLACK.mix(0.55).stroke_width(2),
                ))
                .rd()?
                .label(l.name.clone())
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], BLACK.mix(0.55).stroke_width(2))
                });
        }
        for &i in members {
            let l = &lines[i];
            let col = l.colour;
            chart
                .draw_series(LineSeries::new(l.points.clone(), col.stroke_width(2)))
                .rd()?
                .label(l.name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], col.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(font(13.0))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .draw()
            .rd()?;
    }
    root.present().rd()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mean_staircase_counts_captures_by_step() {
        // Two worlds: captures at 10 and 30; at 10 and 20. By k: 0 until 10, 1 at 10 (both),
        // 1.5 from 20, 2 from 30, held to the end at 50.
        let a: &[u32] = &[10, 30];
        let b: &[u32] = &[10, 20];
        let p = mean_captured(&[a, b], 50);
        assert_eq!(
            p,
            vec![
                (0.0, 0.0),
                (10.0, 0.0),
                (10.0, 1.0),
                (20.0, 1.0),
                (20.0, 1.5),
                (30.0, 1.5),
                (30.0, 2.0),
                (50.0, 2.0)
            ]
        );
        // A capture at step 0 starts the curve above 0; no captures is flat 0.
        assert_eq!(mean_captured(&[&[0]], 5), vec![(0.0, 1.0), (5.0, 1.0)]);
        assert_eq!(mean_captured(&[&[], &[]], 5), vec![(0.0, 0.0), (5.0, 0.0)]);
    }

    #[test]
    fn many_methods_are_grouped_by_planner() {
        let ms: Vec<String> = [
            "mtpm",
            "tpm",
            "uniform+random",
            "mtpm+tour",
            "tpm+tour",
            "a",
            "b",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let g = groups(&ms);
        let names: Vec<&str> = g.iter().map(|g| g.0.as_str()).collect();
        assert_eq!(names, ["aco_apf", "random", "tour"]);
        assert_eq!(g[0].1, [0, 1, 5, 6]);
        assert_eq!(g[2].1, [3, 4]);
        assert_eq!(groups(&ms[..3]).len(), 1);
    }
}
