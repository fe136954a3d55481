//! The files armc is given, read in one guarded place: regular files only (a directory, a FIFO
//! or a device such as `/dev/zero` is refused before it is opened), at most [`MAX_BYTES`], with
//! an error that names the file. And the check that no output path is one of the inputs.

use std::io::Read;
use std::path::{Path, PathBuf};

/// The largest input armc reads: programs, scenes and robot descriptions are far smaller.
pub const MAX_BYTES: u64 = 16 << 20;

/// Why a file was not read.
#[derive(Clone, Debug, PartialEq)]
pub struct FileError {
    pub path: PathBuf,
    /// What the file is for: "scene", "robot description"; empty for a program.
    pub what: &'static str,
    pub reason: Reason,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Reason {
    /// The system's own error: missing, no permission, ….
    Io(String),
    /// Not a regular file: what it is instead ("a directory", "a FIFO", …).
    NotAFile(&'static str),
    /// Larger than the cap, in bytes.
    TooLarge { size: u64, max: u64 },
    /// Text was expected, and the bytes are not UTF-8.
    NotUtf8,
}

impl std::fmt::Display for Reason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Reason::Io(m) => f.write_str(m),
            Reason::NotAFile(kind) => write!(f, "it is {kind}, not a regular file"),
            Reason::TooLarge { size, max } => {
                write!(f, "it holds {size} bytes, more than the {} MiB armc reads", max >> 20)
            }
            Reason::NotUtf8 => f.write_str("stream did not contain valid UTF-8"),
        }
    }
}

impl std::fmt::Display for FileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.what {
            "" => write!(f, "cannot read {}: {}", self.path.display(), self.reason),
            what => write!(f, "cannot read {what} {}: {}", self.path.display(), self.reason),
        }
    }
}

/// What a path that is not a regular file is, in words.
fn kind_of(m: &std::fs::Metadata) -> &'static str {
    let t = m.file_type();
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// Reads a regular file's bytes, at most `max_bytes` of them.
pub fn read_bytes(path: &Path, what: &'static str, max_bytes: u64) -> Result<Vec<u8>, FileError> {
    let err = |reason| FileError { path: path.to_path_buf(), what, reason };
    let regular = |m: &std::fs::Metadata| match m.is_file() {
        true if m.len() > max_bytes => Err(err(Reason::TooLarge { size: m.len(), max: max_bytes })),
        true => Ok(()),
        false => Err(err(Reason::NotAFile(kind_of(m)))),
    };
    // Look before opening: opening a FIFO would wait for a writer.
    regular(&std::fs::metadata(path).map_err(|e| err(Reason::Io(e.to_string())))?)?;
    let file = std::fs::File::open(path).map_err(|e| err(Reason::Io(e.to_string())))?;
    // And again on what was opened, in case the path changed in between.
    regular(&file.metadata().map_err(|e| err(Reason::Io(e.to_string())))?)?;
    let mut bytes = Vec::new();
    file.take(max_bytes + 1).read_to_end(&mut bytes).map_err(|e| err(Reason::Io(e.to_string())))?;
    if bytes.len() as u64 > max_bytes {
        return Err(err(Reason::TooLarge { size: bytes.len() as u64, max: max_bytes }));
    }
    Ok(bytes)
}

/// Reads a regular file as UTF-8 text, at most `max_bytes` of it.
pub fn read_text(path: &Path, what: &'static str, max_bytes: u64) -> Result<String, FileError> {
    let bytes = read_bytes(path, what, max_bytes)?;
    String::from_utf8(bytes).map_err(|_| FileError { path: path.to_path_buf(), what, reason: Reason::NotUtf8 })
}

/// The reader for robot descriptions and the files they name (the twin's model): the text, or
/// why not (the reason only; the caller names the file).
pub fn read_description(path: &Path) -> Result<String, String> {
    read_text(path, "robot description", MAX_BYTES).map_err(|e| e.reason.to_string())
}

/// [`read_description`] in the form robot loading takes it.
pub fn description_reader() -> armc_robot::ReadText {
    std::sync::Arc::new(read_description)
}

/// An input or output file of a command, with what it is for ("the program", "--trace").
pub type Named<'a> = (&'a str, &'a Path);

/// Refuses an output that is one of the inputs (compared as canonical paths), before anything
/// is written: the message says which.
pub fn check_outputs(inputs: &[Named], outputs: &[Named]) -> Result<(), String> {
    let inputs: Vec<(&str, &Path, PathBuf)> =
        inputs.iter().filter_map(|(name, p)| Some((*name, *p, std::fs::canonicalize(p).ok()?))).collect();
    for (flag, out) in outputs {
        // An output that does not exist yet is no input.
        let Ok(canonical) = std::fs::canonicalize(out) else { continue };
        if let Some((name, path, _)) = inputs.iter().find(|(_, _, c)| *c == canonical) {
            return Err(format!(
                "{flag} {} is {name} {}: refusing to write over an input",
                out.display(),
                path.display()
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("armc-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn reads_regular_files_and_refuses_the_rest() {
        let f = tmp("a.txt");
        std::fs::write(&f, "hello").unwrap();
        assert_eq!(read_text(&f, "", MAX_BYTES).unwrap(), "hello");
        let e = read_text(&f, "scene", 3).unwrap_err();
        assert_eq!(e.reason, Reason::TooLarge { size: 5, max: 3 });
        let dir = f.parent().unwrap();
        let e = read_text(dir, "scene", MAX_BYTES).unwrap_err();
        assert_eq!(e.reason, Reason::NotAFile("a directory"));
        assert!(e.to_string().starts_with(&format!("cannot read scene {}: it is a directory", dir.display())));
        #[cfg(unix)]
        assert_eq!(read_bytes(Path::new("/dev/zero"), "", MAX_BYTES).unwrap_err().reason, Reason::NotAFile("a device"));
        let missing = read_text(&tmp("missing"), "", MAX_BYTES).unwrap_err();
        assert!(matches!(missing.reason, Reason::Io(_)));
        std::fs::write(&f, [0xff, 0xfe]).unwrap();
        assert_eq!(read_text(&f, "", MAX_BYTES).unwrap_err().reason, Reason::NotUtf8);
        assert_eq!(read_bytes(&f, "", MAX_BYTES).unwrap(), [0xff, 0xfe]);
    }

    #[test]
    fn an_output_onto_an_input_is_refused() {
        let f = tmp("p.arm");
        std::fs::write(&f, "x").unwrap();
        let other = tmp("out.csv");
        let same = f.parent().unwrap().join(".").join("p.arm");
        assert!(check_outputs(&[("the program", &f)], &[("-o", &other)]).is_ok());
        let e = check_outputs(&[("the program", &f)], &[("-o", &other), ("--plot", &same)]).unwrap_err();
        assert!(e.starts_with("--plot ") && e.contains("is the program"), "{e}");
    }
}
