//! A program's text with its name, and the map from byte offsets to lines and columns.

use crate::span::{LineCol, Span};

/// One source file as the front end sees it: always valid UTF-8 text (bytes that are not
/// are replaced, and reported by [`SourceFile::from_bytes`]'s caller as E100).
#[derive(Clone, Debug)]
pub struct SourceFile {
    pub name: String,
    pub text: String,
    line_starts: Vec<usize>,
}

impl SourceFile {
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Self {
        let text = text.into();
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        SourceFile { name: name.into(), text, line_starts }
    }

    /// Decodes raw bytes. Returns the file (bad bytes replaced by U+FFFD) and, if the bytes were
    /// not UTF-8, the offset of the first bad byte, which is also valid in the decoded text.
    pub fn from_bytes(name: impl Into<String>, bytes: &[u8]) -> (Self, Option<usize>) {
        match std::str::from_utf8(bytes) {
            Ok(s) => (Self::new(name, s), None),
            Err(e) => (Self::new(name, String::from_utf8_lossy(bytes).into_owned()), Some(e.valid_up_to())),
        }
    }

    /// The 1-based line and character column of a byte offset (clamped to the text).
    pub fn line_col(&self, offset: usize) -> LineCol {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&s| s <= offset) - 1;
        let mut start = self.line_starts[line];
        let mut end = offset;
        while !self.text.is_char_boundary(end) {
            end -= 1;
        }
        start = start.min(end);
        LineCol { line: line + 1, column: self.text[start..end].chars().count() + 1 }
    }

    /// The 1-based line of a byte offset.
    pub fn line_of(&self, offset: usize) -> usize {
        self.line_col(offset).line
    }

    pub fn slice(&self, span: Span) -> &str {
        self.text.get(span.start..span.end).unwrap_or("")
    }
}
