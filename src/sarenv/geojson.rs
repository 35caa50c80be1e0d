//! Plans as GeoJSON: a FeatureCollection of LineStrings, one a UAV, in metres in the dataset's
//! frame (SAREnv's UTM frame when the dataset has its metadata, the local frame otherwise), so
//! SAREnv's own evaluator can score them.

use super::path::Path;
use serde_json::{Value, json};

/// The FeatureCollection of `paths` (a UAV's empty path is an empty LineString).
pub fn feature_collection(paths: &[Path], dataset: &str, planner: &str) -> Value {
    let features: Vec<Value> = paths
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let coords: Vec<[f64; 2]> = p.iter().map(|&(x, y)| [round(x), round(y)]).collect();
            json!({
                "type": "Feature",
                "properties": { "uav": i, "dataset": dataset, "planner": planner },
                "geometry": { "type": "LineString", "coordinates": coords },
            })
        })
        .collect();
    json!({ "type": "FeatureCollection", "features": features })
}

/// Millimetres are plenty, and keep the files small and stable.
fn round(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// Read the LineStrings back (for tests and for scoring a plan made elsewhere).
pub fn read_paths(v: &Value) -> Option<Vec<Path>> {
    v.get("features")?
        .as_array()?
        .iter()
        .map(|f| {
            f.get("geometry")?
                .get("coordinates")?
                .as_array()?
                .iter()
                .map(|c| Some((c.get(0)?.as_f64()?, c.get(1)?.as_f64()?)))
                .collect()
        })
        .collect()
}
