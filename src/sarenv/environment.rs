//! A SAREnv environment: a dataset's master heatmap cropped to the disc of a named size round
//! the last known point, as SAREnv's loader builds it.
//!
//! A dataset is a folder with `heatmap.npy` and, optionally, `features.geojson` (SAREnv's
//! metadata: `bounds`, `meter_per_bin`, `environment_type`, `climate`), or a bare `.npy`. A bare
//! map is flat, temperate, 30 m per bin, in the local frame: `minx = miny = 0`, the centre of a
//! W x H map at (15 W, 30 ceil(H / 2)) m: (15 W, 15 H) for even sizes, as the data README says;
//! for an odd number of rows, half a bin further north, where SAREnv's own centres fall (the
//! only choice that reproduces its published table on datasets with 659 rows).
//!
//! The crop, following SAREnv's rules:
//! - the disc's radius comes from SAREnv's table ([`radius_km`]) by size, type and climate;
//! - the map is cut to the disc's bounding box: columns `trunc((cx - r - minx) / m)` up to
//!   (excluding) `trunc((cx + r - minx) / m)`, likewise rows, clipped to the map;
//! - bins outside the disc are zeroed ([`MaskRule`]) and the rest is **not** renormalised;
//! - the environment's extent is the disc's bounding box `(cx - r, cy - r, cx + r, cy + r)` and
//!   its bin size that extent divided by the crop's bins, which is what SAREnv's evaluator and
//!   Greedy use. For a map of odd width this frame is half a bin off the master's (SAREnv does
//!   the same; `docs/SARENV.md` says so).

use super::npy::{Grid, NpyError, read_npy};
use std::path::{Path, PathBuf};

/// An environment size of SAREnv.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Size {
    /// `small`.
    Small,
    /// `medium`.
    Medium,
    /// `large`.
    Large,
    /// `xlarge`.
    XLarge,
}

impl Size {
    /// Every size, smallest first.
    pub const ALL: [Size; 4] = [Size::Small, Size::Medium, Size::Large, Size::XLarge];

    /// SAREnv's name.
    pub fn name(self) -> &'static str {
        match self {
            Size::Small => "small",
            Size::Medium => "medium",
            Size::Large => "large",
            Size::XLarge => "xlarge",
        }
    }

    /// From SAREnv's name.
    pub fn parse(s: &str) -> Option<Size> {
        Size::ALL.into_iter().find(|z| z.name() == s)
    }
}

/// SAREnv's disc radius (km) for an environment type (`flat`, `mountainous`), climate
/// (`temperate`, `dry`) and size (SAREnv's `utils/lost_person_behavior.py`).
pub fn radius_km(env_type: &str, climate: &str, size: Size) -> Option<f64> {
    let row: [f64; 4] = match (env_type, climate) {
        ("flat", "temperate") => [0.6, 1.8, 3.2, 9.9],
        ("flat", "dry") => [1.3, 2.1, 6.6, 13.1],
        ("mountainous", "temperate") => [1.1, 3.1, 5.8, 18.3],
        ("mountainous", "dry") => [1.6, 3.2, 6.5, 19.3],
        _ => return None,
    };
    Some(row[size as usize])
}

/// Which bins of the bounding box count as inside the disc.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MaskRule {
    /// SAREnv's loader: the bin's integer (row, column) index in the master, compared with the
    /// centre in bin units, `(col - cx_px)^2 + (row - cy_px)^2 <= r_px^2`; that is, the bin's
    /// south-west corner within the radius.
    #[default]
    BinIndex,
    /// The bin's centre within the radius (the rule as the data README words it).
    BinCentre,
}

/// A dataset's master map and where it lies.
#[derive(Debug, Clone)]
pub struct Master {
    /// The dataset's name: the folder's name, or the `.npy`'s stem.
    pub name: String,
    /// The file the heatmap came from (for messages).
    pub source: PathBuf,
    /// The master heatmap (row 0 south).
    pub grid: Grid,
    /// `(minx, miny, maxx, maxy)` in metres.
    pub bounds: [f64; 4],
    /// Metres per bin.
    pub meter_per_bin: f64,
    /// The last known point, metres.
    pub center: (f64, f64),
    /// `flat` or `mountainous`.
    pub env_type: String,
    /// `temperate` or `dry`.
    pub climate: String,
}

/// The environment a plan is scored on.
#[derive(Debug, Clone)]
pub struct Environment {
    /// The dataset's name.
    pub name: String,
    /// The size.
    pub size: Size,
    /// `flat` or `mountainous`.
    pub env_type: String,
    /// `temperate` or `dry`.
    pub climate: String,
    /// The cropped heatmap, zero outside the disc, not renormalised.
    pub heatmap: Grid,
    /// `(minx, miny, maxx, maxy)`: the disc's bounding box, metres.
    pub extent: [f64; 4],
    /// Bin size `(dx, dy)` in this frame, metres.
    pub cell: (f64, f64),
    /// The last known point, where every UAV launches.
    pub center: (f64, f64),
    /// The disc's radius, metres.
    pub radius: f64,
    /// The master's metres per bin (SAREnv samples paths every `ceil(meter_per_bin / 2)` m).
    pub meter_per_bin: f64,
}

impl Environment {
    /// The centre of bin (row, col) in metres.
    pub fn bin_centre(&self, row: usize, col: usize) -> (f64, f64) {
        (
            self.extent[0] + (col as f64 + 0.5) * self.cell.0,
            self.extent[1] + (row as f64 + 0.5) * self.cell.1,
        )
    }
}

/// Why a dataset could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// Neither a folder nor a `.npy` file.
    #[error("{}: no such dataset (expected a SAREnv dataset folder holding heatmap.npy, or a .npy heatmap)", .0.display())]
    Missing(PathBuf),
    /// A folder without `heatmap.npy`.
    #[error("{}: not a SAREnv dataset folder: it has no heatmap.npy", .0.display())]
    NoHeatmap(PathBuf),
    /// The heatmap is unreadable.
    #[error(transparent)]
    Npy(#[from] NpyError),
    /// `features.geojson` is unreadable or lacks what is needed.
    #[error("{}: {what}", path.display())]
    Features {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        what: String,
    },
    /// The type/climate pair is not in SAREnv's table.
    #[error("{}: environment type {env_type:?} with climate {climate:?} is not in SAREnv's table (flat or mountainous, temperate or dry)", path.display())]
    Kind {
        /// The dataset.
        path: PathBuf,
        /// Its type.
        env_type: String,
        /// Its climate.
        climate: String,
    },
    /// The disc misses the map.
    #[error("{}: the {size} disc round the centre lies outside the map", path.display())]
    Empty {
        /// The dataset.
        path: PathBuf,
        /// The size.
        size: &'static str,
    },
}

/// Load a dataset folder or a bare `.npy`.
pub fn load_master(path: &Path) -> Result<Master, DatasetError> {
    let name_of = |p: &Path, stem: bool| {
        let n = if stem { p.file_stem() } else { p.file_name() };
        n.map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| p.display().to_string())
    };
    if path.is_dir() {
        let heat = path.join("heatmap.npy");
        if !heat.is_file() {
            return Err(DatasetError::NoHeatmap(path.to_path_buf()));
        }
        let grid = read_npy(&heat)?;
        let features = path.join("features.geojson");
        let mut m = local_master(name_of(path, false), heat, grid);
        if features.is_file() {
            apply_features(&mut m, &features)?;
        }
        Ok(m)
    } else if path.is_file() {
        let grid = read_npy(path)?;
        Ok(local_master(name_of(path, true), path.to_path_buf(), grid))
    } else {
        Err(DatasetError::Missing(path.to_path_buf()))
    }
}

/// A master in the local frame: 30 m bins from (0, 0), centre mid-map, flat temperate.
pub fn local_master(name: String, source: PathBuf, grid: Grid) -> Master {
    let m = 30.0;
    let (w, h) = (grid.width as f64 * m, grid.height as f64 * m);
    // SAREnv's own centres, measured: half-way along x, and along y rounded up to a whole bin
    // (the same as 15 W, 15 H for even sizes; docs/SARENV.md).
    let grid_rows_half_up = grid.height.div_ceil(2) as f64;
    Master {
        name,
        source,
        grid,
        bounds: [0.0, 0.0, w, h],
        meter_per_bin: m,
        center: (w / 2.0, m * grid_rows_half_up),
        env_type: "flat".into(),
        climate: "temperate".into(),
    }
}

/// Take bounds, bin size, type and climate from SAREnv's `features.geojson`. The centre is the
/// bounds' midpoint: SAREnv builds the master as a square round the last known point (it
/// stores that point in longitude/latitude, which this reader does not project).
fn apply_features(m: &mut Master, path: &Path) -> Result<(), DatasetError> {
    let bad = |what: String| DatasetError::Features {
        path: path.to_path_buf(),
        what,
    };
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
    if let Some(b) = v.get("bounds") {
        let b: Vec<f64> = b
            .as_array()
            .map(|a| a.iter().filter_map(serde_json::Value::as_f64).collect())
            .unwrap_or_default();
        if b.len() != 4 || !(b[2] > b[0] && b[3] > b[1]) {
            return Err(bad(format!(
                "\"bounds\" must be [minx, miny, maxx, maxy] with max > min, found {}",
                v["bounds"]
            )));
        }
        m.bounds = [b[0], b[1], b[2], b[3]];
        m.center = ((b[0] + b[2]) / 2.0, (b[1] + b[3]) / 2.0);
    }
    if let Some(x) = v.get("meter_per_bin") {
        let x = x
            .as_f64()
            .filter(|x| *x > 0.0 && x.is_finite())
            .ok_or_else(|| {
                bad(format!(
                    "\"meter_per_bin\" must be a positive number, found {x}"
                ))
            })?;
        m.meter_per_bin = x;
    }
    for (key, slot) in [
        ("environment_type", &mut m.env_type),
        ("climate", &mut m.climate),
    ] {
        if let Some(x) = v.get(key) {
            *slot = x
                .as_str()
                .ok_or_else(|| bad(format!("{key:?} must be a string, found {x}")))?
                .to_string();
        }
    }
    Ok(())
}

/// Crop `master` to `size`'s disc.
pub fn crop(master: &Master, size: Size, rule: MaskRule) -> Result<Environment, DatasetError> {
    let r_km =
        radius_km(&master.env_type, &master.climate, size).ok_or_else(|| DatasetError::Kind {
            path: master.source.clone(),
            env_type: master.env_type.clone(),
            climate: master.climate.clone(),
        })?;
    let r = r_km * 1000.0;
    let m = master.meter_per_bin;
    let (cx, cy) = master.center;
    let [minx, miny, ..] = master.bounds;
    let (w, h) = (master.grid.width, master.grid.height);
    // `astype(int)` truncates toward zero, then the indices are clipped to the map.
    let idx = |v: f64, n: usize| ((v / m) as i64).clamp(0, n as i64) as usize;
    let (c0, c1) = (idx(cx - r - minx, w), idx(cx + r - minx, w));
    let (r0, r1) = (idx(cy - r - miny, h), idx(cy + r - miny, h));
    if c1 <= c0 || r1 <= r0 {
        return Err(DatasetError::Empty {
            path: master.source.clone(),
            size: size.name(),
        });
    }
    let (cxp, cyp, rp) = ((cx - minx) / m, (cy - miny) / m, r / m);
    let shift = match rule {
        MaskRule::BinIndex => 0.0,
        MaskRule::BinCentre => 0.5,
    };
    let (cw, ch) = (c1 - c0, r1 - r0);
    let mut data = Vec::with_capacity(cw * ch);
    for row in r0..r1 {
        for col in c0..c1 {
            let (dx, dy) = (col as f64 + shift - cxp, row as f64 + shift - cyp);
            let inside = dx * dx + dy * dy <= rp * rp;
            data.push(if inside {
                master.grid.at(row, col)
            } else {
                0.0
            });
        }
    }
    let extent = [cx - r, cy - r, cx + r, cy + r];
    Ok(Environment {
        name: master.name.clone(),
        size,
        env_type: master.env_type.clone(),
        climate: master.climate.clone(),
        heatmap: Grid {
            width: cw,
            height: ch,
            data,
        },
        extent,
        cell: (2.0 * r / cw as f64, 2.0 * r / ch as f64),
        center: (cx, cy),
        radius: r,
        meter_per_bin: m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform(w: usize, h: usize) -> Master {
        let grid = Grid {
            width: w,
            height: h,
            data: vec![1.0 / (w * h) as f64; w * h],
        };
        local_master("u".into(), "u.npy".into(), grid)
    }

    #[test]
    fn radius_table_is_sarenvs() {
        assert_eq!(radius_km("flat", "temperate", Size::Medium), Some(1.8));
        assert_eq!(radius_km("mountainous", "dry", Size::XLarge), Some(19.3));
        assert_eq!(radius_km("flat", "polar", Size::Small), None);
    }

    #[test]
    fn medium_crop_of_a_660_map_is_120_bins_of_30_m_not_renormalised() {
        let e = crop(&uniform(660, 660), Size::Medium, MaskRule::BinIndex).unwrap();
        assert_eq!((e.heatmap.width, e.heatmap.height), (120, 120));
        assert_eq!(e.center, (9900.0, 9900.0));
        assert_eq!(e.extent, [8100.0, 8100.0, 11700.0, 11700.0]);
        assert_eq!(e.cell, (30.0, 30.0));
        // Inside count: integer offsets (i, j) in -60..60 with i^2 + j^2 <= 3600.
        let mut n = 0;
        for i in -60i64..60 {
            for j in -60i64..60 {
                n += usize::from(i * i + j * j <= 3600);
            }
        }
        let inside = e.heatmap.data.iter().filter(|v| **v > 0.0).count();
        assert_eq!(inside, n);
        let share = e.heatmap.sum();
        assert!((share - n as f64 / (660.0 * 660.0)).abs() < 1e-12);
        // Corners are outside, the centre bin inside.
        assert_eq!(e.heatmap.at(0, 0), 0.0);
        assert!(e.heatmap.at(60, 60) > 0.0);
    }

    #[test]
    fn odd_sizes_put_the_centre_where_sarenv_does() {
        let e = crop(&uniform(659, 659), Size::Medium, MaskRule::BinCentre).unwrap();
        assert_eq!((e.heatmap.width, e.heatmap.height), (120, 120));
        // x: half-way, 9885 m; the crop starts at column trunc(8085 / 30) = 269, half a bin
        // west of the extent. y: rounded up to 330 bins, 9900 m; rows from 270.
        assert_eq!(e.center, (9885.0, 9900.0));
        assert_eq!(e.extent[0], 8085.0);
        assert_eq!(e.extent[1], 8100.0);
    }
}
