//! The JSON course format: `{"name": .., "description": .., "regions": [{"from", "to", "height"}, ..]}`.

use std::fmt::Write as _;
use std::path::Path;

use serde::Deserialize;

use super::{Region, Terrain, TerrainError};

/// The on-disk layout; `name` and `description` are optional.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TerrainFile {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: Option<String>,
    regions: Vec<Region>,
}

impl Terrain {
    /// Parses and validates a terrain from its JSON text.
    ///
    /// Unknown fields are rejected at both the top level and in regions.
    pub fn from_json_str(s: &str) -> Result<Terrain, TerrainError> {
        parse(s, None)
    }

    /// Reads, parses and validates a terrain JSON file.
    ///
    /// The path must be a regular file (checked before it is opened, so a FIFO
    /// never blocks) of at most [`MAX_FILE_BYTES`](super::MAX_FILE_BYTES) (the read stops there, so a
    /// device or a growing file cannot exhaust memory).
    pub fn from_path(path: &Path) -> Result<Terrain, TerrainError> {
        let text = super::file::read_capped(path)?;
        parse(&text, Some(path))
    }

    /// Serialises to the JSON course format (one region per line), which
    /// [`Terrain::from_json_str`] reads back.
    ///
    /// Numbers are written in shortest round-trip form. Note that serde_json
    /// parses back bit-exactly only with its `float_roundtrip` feature; without
    /// it, arbitrary (e.g. perturbed) values may come back off by an ulp.
    pub fn to_json_string(&self) -> String {
        let mut out = String::from("{\n");
        if let Some(name) = self.name() {
            let _ = writeln!(out, "  \"name\": {},", json_string(name));
        }
        if let Some(description) = self.description() {
            let _ = writeln!(out, "  \"description\": {},", json_string(description));
        }
        out.push_str("  \"regions\": [\n");
        let n = self.regions().len();
        for (i, r) in self.regions().iter().enumerate() {
            let _ = write!(
                out,
                "    {{\"from\": {}, \"to\": {}, \"height\": {}}}",
                json_number(r.from),
                json_number(r.to),
                json_number(r.height)
            );
            out.push_str(if i + 1 < n { ",\n" } else { "\n" });
        }
        out.push_str("  ]\n}\n");
        out
    }
}

fn parse(s: &str, path: Option<&Path>) -> Result<Terrain, TerrainError> {
    let file: TerrainFile = serde_json::from_str(s).map_err(|source| TerrainError::Json {
        path: path.map(Path::to_path_buf),
        source,
    })?;
    Ok(Terrain::new(file.regions)?.with_meta(file.name, file.description))
}

fn json_string(s: &str) -> String {
    serde_json::Value::String(s.to_owned()).to_string()
}

fn json_number(x: f64) -> String {
    // Validated terrains are finite, so `null` is unreachable.
    serde_json::Number::from_f64(x).map_or_else(|| "null".to_owned(), |n| n.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(s: &str) -> TerrainError {
        Terrain::from_json_str(s).expect_err("should be rejected")
    }

    #[test]
    fn parses_minimal_and_meta() {
        let t = Terrain::from_json_str(r#"{"regions": [{"from": 0, "to": 1, "height": 0.5}]}"#)
            .unwrap();
        assert_eq!(t.regions(), &[Region::new(0.0, 1.0, 0.5)]);
        assert_eq!((t.name(), t.description()), (None, None));
        let t = Terrain::from_json_str(
            r#"{"name": "a", "description": "b", "regions": [{"from": 0, "to": 1, "height": 0}]}"#,
        )
        .unwrap();
        assert_eq!((t.name(), t.description()), (Some("a"), Some("b")));
    }

    #[test]
    fn no_regions() {
        assert!(matches!(err(r#"{"regions": []}"#), TerrainError::NoRegions));
    }

    #[test]
    fn empty_region() {
        let e = err(r#"{"regions": [{"from": 0, "to": 1, "height": 0},
                                    {"from": 2, "to": 2, "height": 0}]}"#);
        assert!(
            matches!(e, TerrainError::EmptyRegion { region: 1, .. }),
            "{e}"
        );
        let e = err(r#"{"regions": [{"from": 4.0, "to": 3.5, "height": 0}]}"#);
        assert!(
            matches!(e, TerrainError::EmptyRegion { region: 0, .. }),
            "{e}"
        );
    }

    #[test]
    fn out_of_order_is_checked_before_overlap() {
        let e = err(r#"{"regions": [{"from": 0, "to": 1, "height": 0},
                                    {"from": 2, "to": 3, "height": 0},
                                    {"from": 1.5, "to": 1.8, "height": 0}]}"#);
        assert!(
            matches!(e, TerrainError::OutOfOrder { region: 2, from, previous_from }
                if from == 1.5 && previous_from == 2.0),
            "{e}"
        );
    }

    #[test]
    fn overlap_but_touching_is_fine() {
        let e = err(r#"{"regions": [{"from": 0, "to": 1, "height": 0},
                                    {"from": 0.5, "to": 3, "height": 0}]}"#);
        assert!(
            matches!(e, TerrainError::Overlap { region: 1, at } if at == 0.5),
            "{e}"
        );
        let ok = r#"{"regions": [{"from": 0, "to": 1, "height": 0},
                                  {"from": 1, "to": 3, "height": 1}]}"#;
        assert_eq!(Terrain::from_json_str(ok).unwrap().regions().len(), 2);
    }

    #[test]
    fn unknown_fields_rejected_at_both_levels() {
        let e = err(r#"{"regions": [{"from": 0, "to": 1, "height": 0}], "extra": 1}"#);
        assert!(matches!(e, TerrainError::Json { .. }), "{e}");
        assert!(e.to_string().contains("extra"), "{e}");
        let e = err(r#"{"regions": [{"from": 0, "to": 1, "height": 0, "slope": 2}]}"#);
        assert!(matches!(e, TerrainError::Json { .. }), "{e}");
        assert!(e.to_string().contains("slope"), "{e}");
    }

    #[test]
    fn json_errors_carry_line_and_column() {
        let e = err("{\"regions\": [\n  {\"from\": 0, \"to\": 1}\n]}");
        assert!(matches!(e, TerrainError::Json { .. }), "{e}");
        assert!(
            e.to_string().contains("height") && e.to_string().contains("line 2"),
            "{e}"
        );
        let e = err("{\"regions\": [,]}");
        assert!(e.to_string().contains("column"), "{e}");
        assert!(matches!(err(r#"{"name": "x"}"#), TerrainError::Json { .. }));
    }

    #[test]
    fn out_of_range_numbers_are_rejected() {
        // serde_json refuses 1e999 itself ("number out of range"); either way it never
        // becomes an infinite region bound.
        let e = err(r#"{"regions": [{"from": 0, "to": 1e999, "height": 0}]}"#);
        assert!(
            matches!(
                e,
                TerrainError::Json { .. } | TerrainError::NonFinite { region: 0, .. }
            ),
            "{e}"
        );
        let e = err(r#"{"regions": [{"from": 0, "to": 1, "height": NaN}]}"#);
        assert!(matches!(e, TerrainError::Json { .. }), "{e}");
    }

    #[test]
    fn io_error_names_the_path() {
        let path = std::env::temp_dir().join("stride-terrain-does-not-exist-7f3a.json");
        let e = Terrain::from_path(&path).unwrap_err();
        assert!(
            matches!(&e, TerrainError::Io { path: p, .. } if *p == path),
            "{e}"
        );
    }

    #[test]
    fn json_error_from_file_names_the_path() {
        let path =
            std::env::temp_dir().join(format!("stride-terrain-bad-{}.json", std::process::id()));
        std::fs::write(&path, "{\"regions\": 3}").unwrap();
        let e = Terrain::from_path(&path).unwrap_err();
        let _ = std::fs::remove_file(&path);
        assert!(
            matches!(&e, TerrainError::Json { path: Some(p), .. } if *p == path),
            "{e}"
        );
        assert!(e.to_string().contains("stride-terrain-bad-"), "{e}");
    }

    #[test]
    fn round_trip() {
        let t = Terrain::from_json_str(
            r#"{"name": "q\"uote", "regions": [{"from": -1, "to": 0.3, "height": 1e-3},
                                                {"from": 0.3, "to": 2.5, "height": -0.25}]}"#,
        )
        .unwrap();
        let s = t.to_json_string();
        assert_eq!(Terrain::from_json_str(&s).unwrap(), t, "{s}");
        let t = t.with_meta(None, Some("line\nbreak".into()));
        assert_eq!(Terrain::from_json_str(&t.to_json_string()).unwrap(), t);
    }

    #[test]
    fn round_trip_of_arbitrary_heights_is_within_an_ulp() {
        let base = Terrain::from_json_str(
            r#"{"regions": [{"from": 0, "to": 1, "height": 0}, {"from": 1, "to": 2, "height": 0},
                             {"from": 3, "to": 4, "height": 0}]}"#,
        )
        .unwrap();
        let t = base
            .with_heights_perturbed(|i, _| (i as f64 + 0.1) / 3.0 * std::f64::consts::PI)
            .unwrap();
        let back = Terrain::from_json_str(&t.to_json_string()).unwrap();
        for (a, b) in t.regions().iter().zip(back.regions()) {
            assert_eq!((a.from, a.to), (b.from, b.to));
            assert!((a.height - b.height).abs() <= 4.0 * f64::EPSILON * a.height.abs());
        }
    }
}
