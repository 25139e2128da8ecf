//! Reading a terrain file: a regular file, and not too large.

use std::io::Read as _;
use std::path::Path;

use super::TerrainError;

/// The largest terrain file read, bytes (64 MiB).
///
/// The generators' longest course ([`super::generate::MAX_LENGTH`], 1 000 km) is
/// 37 MB of JSON (rough, 607 k regions) or 45 MB (hazards, 733 k regions), so
/// every course they write reads back (the 45 MB one in 1.3 s at a 110 MB peak).
/// Anything larger is not a course this project makes.
pub const MAX_FILE_BYTES: u64 = 64 << 20;

/// Reads `path` as text if it is a regular file of at most [`MAX_FILE_BYTES`].
pub(super) fn read_capped(path: &Path) -> Result<String, TerrainError> {
    let io = |source| TerrainError::Io {
        path: path.to_path_buf(),
        source,
    };
    check_file(path, &std::fs::metadata(path).map_err(io)?)?;
    let file = std::fs::File::open(path).map_err(io)?;
    // The path may have been replaced between the check and the open.
    check_file(path, &file.metadata().map_err(io)?)?;
    let mut text = String::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(io)?;
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(TerrainError::TooLarge {
            path: path.to_path_buf(),
            size: None,
            max: MAX_FILE_BYTES,
        });
    }
    Ok(text)
}

fn check_file(path: &Path, meta: &std::fs::Metadata) -> Result<(), TerrainError> {
    let kind = meta.file_type();
    if !kind.is_file() {
        return Err(TerrainError::NotAFile {
            path: path.to_path_buf(),
            kind: file_kind(kind),
        });
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(TerrainError::TooLarge {
            path: path.to_path_buf(),
            size: Some(meta.len()),
            max: MAX_FILE_BYTES,
        });
    }
    Ok(())
}

#[cfg(unix)]
fn file_kind(kind: std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt as _;
    if kind.is_dir() {
        "a directory"
    } else if kind.is_fifo() {
        "a FIFO"
    } else if kind.is_char_device() || kind.is_block_device() {
        "a device"
    } else if kind.is_socket() {
        "a socket"
    } else {
        "not a file"
    }
}

#[cfg(not(unix))]
fn file_kind(kind: std::fs::FileType) -> &'static str {
    if kind.is_dir() {
        "a directory"
    } else {
        "not a file"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::Terrain;

    fn temp(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("stride-terrain-{name}-{}", std::process::id()))
    }

    #[test]
    fn a_directory_or_device_is_refused_before_reading() {
        let e = Terrain::from_path(&std::env::temp_dir()).unwrap_err();
        assert!(
            matches!(
                e,
                TerrainError::NotAFile {
                    kind: "a directory",
                    ..
                }
            ),
            "{e}"
        );
        #[cfg(unix)]
        {
            // /dev/zero never ends: reading it would exhaust memory.
            let e = Terrain::from_path(Path::new("/dev/zero")).unwrap_err();
            assert!(
                matches!(
                    e,
                    TerrainError::NotAFile {
                        kind: "a device",
                        ..
                    }
                ),
                "{e}"
            );
            assert!(e.to_string().contains("/dev/zero"), "{e}");
        }
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_without_a_writer_is_refused_not_waited_on() {
        let path = temp("fifo");
        let _ = std::fs::remove_file(&path);
        let made = std::process::Command::new("mkfifo")
            .arg(&path)
            .status()
            .expect("mkfifo runs");
        assert!(made.success());
        let e = Terrain::from_path(&path);
        let _ = std::fs::remove_file(&path);
        let e = e.unwrap_err();
        assert!(
            matches!(e, TerrainError::NotAFile { kind: "a FIFO", .. }),
            "{e}"
        );
    }

    #[test]
    fn a_file_over_the_cap_is_refused_with_its_size() {
        let path = temp("big");
        let file = std::fs::File::create(&path).unwrap();
        // Sparse: no disk space used.
        file.set_len(MAX_FILE_BYTES + 1).unwrap();
        drop(file);
        let e = Terrain::from_path(&path);
        let _ = std::fs::remove_file(&path);
        let e = e.unwrap_err();
        assert!(
            matches!(e, TerrainError::TooLarge { size: Some(s), max, .. }
                if s == MAX_FILE_BYTES + 1 && max == MAX_FILE_BYTES),
            "{e}"
        );
        assert!(e.to_string().contains(&MAX_FILE_BYTES.to_string()), "{e}");
    }

    #[test]
    fn a_file_at_the_cap_is_read() {
        let path = temp("cap");
        let doc = r#"{"regions": [{"from": 0, "to": 1, "height": 0}]}"#;
        let pad = usize::try_from(MAX_FILE_BYTES).unwrap() - doc.len();
        std::fs::write(&path, format!("{doc}{}", " ".repeat(pad))).unwrap();
        let t = Terrain::from_path(&path);
        let _ = std::fs::remove_file(&path);
        assert_eq!(t.unwrap().regions().len(), 1);
    }
}
