//! The courses shipped with the crate (`core/courses/*.json`), embedded at compile time.

use std::io::ErrorKind;
use std::path::Path;

use super::{Terrain, TerrainError};

const BUILTINS: [(&str, &str); 5] = [
    ("flat-10m", include_str!("../../courses/flat-10m.json")),
    ("rough-10m", include_str!("../../courses/rough-10m.json")),
    ("well-14m", include_str!("../../courses/well-14m.json")),
    ("risers-12m", include_str!("../../courses/risers-12m.json")),
    (
        "deadend-40m",
        include_str!("../../courses/deadend-40m.json"),
    ),
];

const NAMES: [&str; 5] = [
    BUILTINS[0].0,
    BUILTINS[1].0,
    BUILTINS[2].0,
    BUILTINS[3].0,
    BUILTINS[4].0,
];

impl Terrain {
    /// The builtin course `name` (one of [`Terrain::builtin_names`]), or `None`.
    pub fn builtin(name: &str) -> Option<Terrain> {
        let (_, json) = BUILTINS.iter().find(|(n, _)| *n == name)?;
        Terrain::from_json_str(json).ok()
    }

    /// Names of the builtin courses: `flat-10m`, `rough-10m`, `well-14m`, `risers-12m`,
    /// `deadend-40m` (the online planner's dead-end regression case).
    pub fn builtin_names() -> &'static [&'static str] {
        &NAMES
    }

    /// A builtin course by name, or else a terrain JSON file by path.
    ///
    /// Neither a builtin name nor an existing file gives
    /// [`TerrainError::UnknownCourse`], which lists the builtin names.
    pub fn load(name_or_path: &str) -> Result<Terrain, TerrainError> {
        if let Some(t) = Terrain::builtin(name_or_path) {
            return Ok(t);
        }
        match Terrain::from_path(Path::new(name_or_path)) {
            Err(TerrainError::Io { source, .. }) if source.kind() == ErrorKind::NotFound => {
                Err(TerrainError::UnknownCourse {
                    name: name_or_path.to_owned(),
                    builtins: NAMES.join(", "),
                })
            }
            other => other,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_load_with_expected_region_counts() {
        for (name, count) in [
            ("flat-10m", 1),
            ("rough-10m", 11),
            ("well-14m", 11),
            ("risers-12m", 11),
            // 35 in the file; two touching regions of one height are one.
            ("deadend-40m", 34),
        ] {
            let t = Terrain::builtin(name).unwrap_or_else(|| panic!("{name} parses"));
            assert_eq!(t.regions().len(), count, "{name}");
            assert_eq!(t.name(), Some(name));
            assert!(t.description().is_some_and(|d| !d.is_empty()));
            assert_eq!(Terrain::load(name).unwrap(), t);
        }
        assert_eq!(
            Terrain::builtin_names(),
            [
                "flat-10m",
                "rough-10m",
                "well-14m",
                "risers-12m",
                "deadend-40m"
            ]
        );
        assert_eq!(Terrain::builtin("rough-10m").unwrap().span(), (-1.0, 10.5));
        assert!(Terrain::builtin("nope").is_none());
    }

    #[test]
    fn builtins_round_trip() {
        for name in Terrain::builtin_names() {
            let t = Terrain::builtin(name).unwrap();
            assert_eq!(
                Terrain::from_json_str(&t.to_json_string()).unwrap(),
                t,
                "{name}"
            );
        }
    }

    #[test]
    fn load_reads_a_path() {
        let t = Terrain::builtin("well-14m")
            .unwrap()
            .with_meta(Some("tmp".into()), None);
        let path =
            std::env::temp_dir().join(format!("stride-terrain-load-{}.json", std::process::id()));
        std::fs::write(&path, t.to_json_string()).unwrap();
        let loaded = Terrain::load(path.to_str().unwrap());
        let _ = std::fs::remove_file(&path);
        assert_eq!(loaded.unwrap(), t);
    }

    #[test]
    fn unknown_course_lists_builtins() {
        let e = Terrain::load("no-such-course-or-file-9c2e").unwrap_err();
        assert!(
            matches!(&e, TerrainError::UnknownCourse { name, builtins }
                if name == "no-such-course-or-file-9c2e"
                    && builtins == "flat-10m, rough-10m, well-14m, risers-12m, deadend-40m"),
            "{e}"
        );
        assert!(e.to_string().contains("rough-10m"), "{e}");
    }
}
