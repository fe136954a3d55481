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

/// What a file is, for comparing paths: the same file however it is named (a canonical path,
/// and on Unix the device and inode, which a hard link shares); for a file that does not exist
/// yet, its folder's canonical path and its name.
#[derive(Clone, Debug, PartialEq)]
enum Identity {
    Existing { canonical: PathBuf, inode: Option<(u64, u64)> },
    New(PathBuf),
}

impl Identity {
    fn of(path: &Path) -> Option<Identity> {
        match std::fs::canonicalize(path) {
            Ok(canonical) => Some(Identity::Existing { inode: inode(&canonical), canonical }),
            Err(_) => {
                let name = path.file_name()?;
                let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
                Some(Identity::New(std::fs::canonicalize(parent).ok()?.join(name)))
            }
        }
    }

    fn same(&self, other: &Identity) -> bool {
        match (self, other) {
            (Identity::Existing { canonical: a, inode: i }, Identity::Existing { canonical: b, inode: j }) => {
                a == b || (i.is_some() && i == j)
            }
            (Identity::New(a), Identity::New(b)) => a == b,
            _ => false,
        }
    }
}

#[cfg(unix)]
fn inode(path: &Path) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn inode(_: &Path) -> Option<(u64, u64)> {
    None
}

/// The terminal's own streams, which an output may name (`--summary /dev/stdout`).
fn is_stream(path: &Path) -> bool {
    ["/dev/stdout", "/dev/stderr", "/dev/fd/1", "/dev/fd/2"].iter().any(|s| path == Path::new(s))
}

/// Windows' reserved device names (`COM3`, `NUL`, `LPT1.txt`, …): not files on Windows.
pub fn is_reserved_on_windows(path: &Path) -> bool {
    let Some(stem) = path.file_name().and_then(|n| n.to_str()).map(|n| n.split('.').next().unwrap_or(n)) else {
        return false;
    };
    let s = stem.trim_end().to_ascii_uppercase();
    ["CON", "PRN", "AUX", "NUL"].contains(&s.as_str())
        || ((s.starts_with("COM") || s.starts_with("LPT")) && s.len() == 4 && s.as_bytes()[3].is_ascii_digit())
}

/// Refuses, before anything is written, an output that would destroy an input or another
/// output: one that is an input (the same file by any name: a hard link, a symbolic link, `./`),
/// two outputs naming one file, an output that is the robot's serial `port`, and one that is not
/// a regular file (a device, a FIFO, a folder; the terminal's `/dev/stdout` and `/dev/stderr`
/// excepted; on Windows its reserved names such as `COM3`). The message names both files.
pub fn check_outputs(inputs: &[Named], outputs: &[Named], port: Option<&Path>) -> Result<(), String> {
    let known: Vec<(&str, &Path, Identity)> =
        inputs.iter().filter_map(|(name, p)| Some((*name, *p, Identity::of(p)?))).collect();
    let port = port.and_then(|p| Some((p, Identity::of(p)?)));
    let mut seen: Vec<(&str, &Path, Identity)> = Vec::new();
    for (flag, out) in outputs {
        if is_stream(out) {
            continue;
        }
        let shown = out.display();
        if cfg!(windows) && is_reserved_on_windows(out) {
            return Err(format!("{flag} {shown} is a device name on Windows, not a file: refusing to write to it"));
        }
        let Some(id) = Identity::of(out) else { continue };
        if let Some((p, _)) = port.as_ref().filter(|(_, pid)| pid.same(&id)) {
            return Err(format!("{flag} {shown} is the robot's serial port {}: refusing to write to it", p.display()));
        }
        if let Some((name, path, _)) = known.iter().find(|(_, _, k)| k.same(&id)) {
            return Err(format!("{flag} {shown} is {name} {}: refusing to write over an input", path.display()));
        }
        if let Some((other, path, _)) = seen.iter().find(|(_, _, k)| k.same(&id)) {
            return Err(format!(
                "{flag} {shown} and {other} {} name one file: one would replace the other",
                path.display()
            ));
        }
        if let Ok(m) = std::fs::metadata(out) {
            if !m.is_file() {
                return Err(format!("{flag} {shown} is {}: armc writes only regular files", kind_of(&m)));
            }
        }
        seen.push((flag, out, id));
    }
    Ok(())
}

/// A file written whole or not at all: its bytes go to a temporary file beside the target (a
/// symbolic link followed to its file first), which takes the target's permissions if it exists
/// and is renamed over it by [`Replacement::commit`]; dropped uncommitted, it is removed and the
/// target is as it was. The terminal's streams (`/dev/stdout`) are written directly.
pub struct Replacement {
    target: PathBuf,
    /// The temporary file, or `None` for a stream written directly.
    temp: Option<PathBuf>,
    file: Option<std::fs::File>,
}

impl Replacement {
    /// Creates the temporary file now (a folder that cannot be written fails here, before any
    /// work is done).
    pub fn create(path: &Path) -> std::io::Result<Replacement> {
        if is_stream(path) {
            let file = std::fs::OpenOptions::new().write(true).open(path)?;
            return Ok(Replacement { target: path.to_path_buf(), temp: None, file: Some(file) });
        }
        // A symbolic link is replaced at its file, not turned into a file of its own.
        let target = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let dir = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let temp = dir.join(format!(".{name}.{}.armc-part", std::process::id()));
        let file = std::fs::File::create(&temp)?;
        if let Ok(m) = std::fs::metadata(&target) {
            let _ = std::fs::set_permissions(&temp, m.permissions());
        }
        Ok(Replacement { target, temp: Some(temp), file: Some(file) })
    }

    /// The file to write to.
    pub fn file(&mut self) -> &mut std::fs::File {
        self.file.as_mut().expect("a replacement's file is there until it is committed")
    }

    /// Puts the complete file in place of the target.
    pub fn commit(mut self) -> std::io::Result<()> {
        let file = self.file.take().expect("committed once");
        file.sync_all().or_else(|e| if self.temp.is_none() { Ok(()) } else { Err(e) })?;
        drop(file);
        match self.temp.take() {
            Some(temp) => std::fs::rename(&temp, &self.target).inspect_err(|_| {
                let _ = std::fs::remove_file(&temp);
            }),
            None => Ok(()),
        }
    }
}

impl Drop for Replacement {
    fn drop(&mut self) {
        if let Some(temp) = self.temp.take() {
            self.file.take();
            let _ = std::fs::remove_file(temp);
        }
    }
}

/// Writes `bytes` as the whole of `path`, through a [`Replacement`].
pub fn write_whole(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let mut r = Replacement::create(path)?;
    r.file().write_all(bytes)?;
    r.commit()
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
        assert!(check_outputs(&[("the program", &f)], &[("-o", &other)], None).is_ok());
        let e = check_outputs(&[("the program", &f)], &[("-o", &other), ("--plot", &same)], None).unwrap_err();
        assert!(e.starts_with("--plot ") && e.contains("is the program"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn a_hard_link_or_a_symbolic_link_to_an_input_is_the_input() {
        let f = tmp("linked.arm");
        std::fs::write(&f, "x").unwrap();
        let hard = tmp("hard.arm");
        let soft = tmp("soft.arm");
        let _ = std::fs::remove_file(&hard);
        let _ = std::fs::remove_file(&soft);
        std::fs::hard_link(&f, &hard).unwrap();
        std::os::unix::fs::symlink(&f, &soft).unwrap();
        for out in [&hard, &soft] {
            let e = check_outputs(&[("the program", &f)], &[("--trace", out)], None).unwrap_err();
            assert!(e.contains("is the program") && e.contains("refusing to write over an input"), "{e}");
        }
    }

    #[test]
    fn two_outputs_naming_one_file_are_refused_whether_it_exists_or_not() {
        let new = tmp("new-out.json");
        let _ = std::fs::remove_file(&new);
        let again = new.parent().unwrap().join(".").join("new-out.json");
        let e = check_outputs(&[], &[("--trace", &new), ("--summary", &again)], None).unwrap_err();
        assert!(e.starts_with("--summary ") && e.contains("and --trace") && e.contains("name one file"), "{e}");
        std::fs::write(&new, "{}").unwrap();
        assert!(check_outputs(&[], &[("--trace", &new), ("--summary", &again)], None).is_err());
        assert!(check_outputs(&[], &[("--trace", &new), ("--summary", &tmp("other.json"))], None).is_ok());
    }

    #[cfg(unix)]
    #[test]
    fn devices_fifos_folders_and_the_port_are_no_outputs_but_the_terminal_is() {
        let dir = tmp("x").parent().unwrap().to_path_buf();
        let e = check_outputs(&[], &[("--summary", Path::new("/dev/null"))], None).unwrap_err();
        assert!(e.contains("is a device"), "{e}");
        let e = check_outputs(&[], &[("-o", &dir)], None).unwrap_err();
        assert!(e.contains("is a directory"), "{e}");
        let port = Path::new("/dev/null");
        let e = check_outputs(&[], &[("--trace", port)], Some(port)).unwrap_err();
        assert!(e.contains("is the robot's serial port"), "{e}");
        assert!(check_outputs(&[], &[("--summary", Path::new("/dev/stdout"))], None).is_ok());
    }

    #[test]
    fn windows_reserved_names_are_known() {
        for n in ["COM3", "nul", "NUL.txt", "lpt1.csv", "con"] {
            assert!(is_reserved_on_windows(Path::new(n)), "{n}");
        }
        for n in ["COM10", "common.csv", "null", "summary.json", "COMX"] {
            assert!(!is_reserved_on_windows(Path::new(n)), "{n}");
        }
    }

    #[test]
    fn a_replacement_is_whole_or_nothing_and_keeps_a_links_target_and_mode() {
        use std::io::Write;
        let f = tmp("whole.json");
        std::fs::write(&f, "old").unwrap();
        // Dropped before it is committed: the old file stays, and no temporary file is left.
        let mut r = Replacement::create(&f).unwrap();
        r.file().write_all(b"half").unwrap();
        drop(r);
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "old");
        let dir = f.parent().unwrap();
        let leftovers = || {
            std::fs::read_dir(dir)
                .unwrap()
                .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".armc-part"))
                .count()
        };
        assert_eq!(leftovers(), 0);
        write_whole(&f, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "new");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o640)).unwrap();
            let link = tmp("whole-link.json");
            let _ = std::fs::remove_file(&link);
            std::os::unix::fs::symlink(&f, &link).unwrap();
            write_whole(&link, b"through the link").unwrap();
            assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link stays a link");
            assert_eq!(std::fs::read_to_string(&f).unwrap(), "through the link");
            assert_eq!(std::fs::metadata(&f).unwrap().permissions().mode() & 0o777, 0o640);
        }
        assert_eq!(leftovers(), 0);
    }
}
