//! Errors raised while building, parsing or loading a [`Terrain`](super::Terrain).

use std::path::{Path, PathBuf};

/// Everything that can go wrong when building, parsing or loading a terrain.
///
/// Region indices are zero-based positions in the `regions` list.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TerrainError {
    /// The region list is empty: a terrain needs at least one region.
    #[error("terrain has no regions: at least one region is required")]
    NoRegions,
    /// A region field is NaN or infinite.
    #[error("region {region}: `{field}` must be finite, got {value}")]
    NonFinite {
        /// Index of the offending region.
        region: usize,
        /// Name of the offending field (`from`, `to` or `height`).
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A region field beyond the terrain's limit ([`MAX_POSITION`](super::MAX_POSITION)
    /// for `from` and `to`, [`MAX_HEIGHT`](super::MAX_HEIGHT) for `height`).
    #[error("region {region}: `{field}` = {value:?} is beyond the terrain's limit of ±{limit} m")]
    OutOfBounds {
        /// Index of the offending region.
        region: usize,
        /// Name of the offending field (`from`, `to` or `height`).
        field: &'static str,
        /// The offending value.
        value: f64,
        /// The limit, m.
        limit: f64,
    },
    /// A region with `from >= to`.
    #[error("region {region} (from {from:?} to {to:?}): `from` must be less than `to`")]
    EmptyRegion {
        /// Index of the offending region.
        region: usize,
        /// Its `from`.
        from: f64,
        /// Its `to`.
        to: f64,
    },
    /// A region starting before the previous one: regions must be sorted by `from`.
    #[error(
        "region {region} (from {from:?}) starts before region {} (from {previous_from:?}): \
         regions must be sorted by `from`",
        region - 1
    )]
    OutOfOrder {
        /// Index of the offending region.
        region: usize,
        /// Its `from`.
        from: f64,
        /// The previous region's `from`.
        previous_from: f64,
    },
    /// A region starting before the previous one ends (touching is allowed).
    #[error("region {region} overlaps region {}: it starts at {at:?}, before the previous region ends", region - 1)]
    Overlap {
        /// Index of the offending region.
        region: usize,
        /// Where it starts (its `from`).
        at: f64,
    },
    /// Malformed JSON, a missing or unknown field, or an out-of-range number.
    #[error("invalid terrain JSON{}: {source}", in_path(path.as_deref()))]
    Json {
        /// The file being parsed, if any.
        path: Option<PathBuf>,
        /// The underlying error; its message carries line and column.
        #[source]
        source: serde_json::Error,
    },
    /// A terrain path that is not a regular file (a directory, FIFO, device, socket):
    /// reading one could block forever or never end.
    #[error("terrain file {} is not a regular file ({kind}): give a JSON file", path.display())]
    NotAFile {
        /// The path.
        path: PathBuf,
        /// What it is instead.
        kind: &'static str,
    },
    /// A terrain file larger than [`MAX_FILE_BYTES`](super::MAX_FILE_BYTES).
    #[error(
        "terrain file {} is larger than the limit of {max} bytes{}",
        path.display(),
        size.map_or_else(String::new, |s| format!(" ({s} bytes)"))
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its size, when known (a file growing while read has none).
        size: Option<u64>,
        /// The limit, bytes.
        max: u64,
    },
    /// A terrain file could not be read.
    #[error("cannot read terrain file {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// [`Terrain::load`](super::Terrain::load) got neither a builtin course name nor an existing file.
    #[error("unknown course `{name}`: not a builtin course ({builtins}) and no such file")]
    UnknownCourse {
        /// The argument given.
        name: String,
        /// The builtin course names, comma separated.
        builtins: String,
    },
}

fn in_path(path: Option<&Path>) -> String {
    path.map(|p| format!(" in {}", p.display()))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_say_what_and_where() {
        let e = TerrainError::EmptyRegion {
            region: 3,
            from: 4.0,
            to: 3.5,
        };
        assert_eq!(
            e.to_string(),
            "region 3 (from 4.0 to 3.5): `from` must be less than `to`"
        );
        let e = TerrainError::OutOfOrder {
            region: 2,
            from: 1.0,
            previous_from: 2.0,
        };
        assert!(e
            .to_string()
            .contains("region 2 (from 1.0) starts before region 1"));
        let e = TerrainError::Overlap { region: 1, at: 0.5 };
        assert!(e.to_string().contains("region 1 overlaps region 0"));
    }
}
