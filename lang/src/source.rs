//! A program's text with its name, where it was not UTF-8, and the map from byte offsets to lines
//! and columns.

use crate::span::{LineCol, Span};

/// One source file as the front end sees it: always valid UTF-8 text. Bytes that were not are
/// replaced by U+FFFD, and the offset of the first is kept: the front end reports it as E100.
#[derive(Clone, Debug)]
pub struct SourceFile {
    pub name: String,
    pub text: String,
    line_starts: Vec<usize>,
    bad_utf8: Option<usize>,
}

impl SourceFile {
    /// A program's text. A line may end in LF, CRLF or a lone CR (old Mac editors): a lone CR
    /// is read as LF (one byte for one, so every offset stays the file's).
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Self {
        let mut text = text.into();
        if text.contains('\r') {
            let lone = |b: &[u8], i: usize| b[i] == b'\r' && b.get(i + 1) != Some(&b'\n');
            if (0..text.len()).any(|i| lone(text.as_bytes(), i)) {
                let mut bytes = std::mem::take(&mut text).into_bytes();
                for i in 0..bytes.len() {
                    if lone(&bytes, i) {
                        bytes[i] = b'\n';
                    }
                }
                text = String::from_utf8(bytes).unwrap_or_default();
            }
        }
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        SourceFile { name: name.into(), text, line_starts, bad_utf8: None }
    }

    /// Decodes raw bytes, replacing bytes that are not UTF-8 by U+FFFD and keeping the offset of
    /// the first (see [`SourceFile::bad_utf8`]).
    pub fn from_bytes(name: impl Into<String>, bytes: &[u8]) -> Self {
        match std::str::from_utf8(bytes) {
            Ok(s) => Self::new(name, s),
            Err(e) => {
                let mut file = Self::new(name, String::from_utf8_lossy(bytes).into_owned());
                file.bad_utf8 = Some(e.valid_up_to());
                file
            }
        }
    }

    /// The offset of the first byte that was not UTF-8, if any; also valid in the decoded text.
    pub fn bad_utf8(&self) -> Option<usize> {
        self.bad_utf8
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
