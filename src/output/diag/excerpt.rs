//! The lines of a source file around a diagnostic's spans: what miette reads to draw a snippet.
//!
//! miette's own `SourceCode` for a string counts lines from the start of the text on every
//! read, and a `NamedSource` owns its text: rendering N diagnostics of a file that way costs N
//! copies and N scans of the file. An [`Excerpt`] copies only a few lines around each span
//! (found from the span outwards), and knows the line number of each copy from the file's line
//! index, so a diagnostic costs time in proportion to the lines it shows.

use armc_lang::SourceFile;
use miette::{MietteError, MietteSpanContents, SourceCode, SourceSpan, SpanContents};

/// Lines copied before and after each span: more than the one line of context miette shows, so
/// that what it reads inside a window is what it would read in the whole file.
const MARGIN_LINES: usize = 3;

/// Windows of at most this many lines apart are joined into one, so that labels a few lines
/// apart are drawn in one snippet, as miette draws them; farther ones get a snippet each.
const JOIN_GAP_LINES: usize = 64;

/// Some lines of a file, copied with control characters replaced by `?` (one byte for one byte,
/// so that spans still point where they did).
pub struct Excerpt {
    name: String,
    /// In order, disjoint.
    windows: Vec<Window>,
}

struct Window {
    /// Its byte offset in the file: the start of a line.
    start: usize,
    /// The 0-based line number of `start`.
    line: usize,
    text: String,
}

impl Excerpt {
    /// The lines around each span `(start, end)` (byte offsets) of `src`.
    pub fn new(src: &SourceFile, spans: impl Iterator<Item = (usize, usize)>) -> Excerpt {
        let bytes = src.text.as_bytes();
        let len = bytes.len();
        let mut ranges: Vec<(usize, usize)> = spans
            .map(|(a, b)| {
                let (a, b) = (a.min(len), b.min(len));
                (lines_back(bytes, a, MARGIN_LINES), lines_forward(bytes, b.max(a), MARGIN_LINES))
            })
            .collect();
        ranges.sort_unstable();
        let mut joined: Vec<(usize, usize)> = Vec::with_capacity(ranges.len());
        for (a, b) in ranges {
            match joined.last_mut() {
                Some(last) if a <= last.1 || lines_forward(bytes, last.1, JOIN_GAP_LINES) >= a => {
                    last.1 = last.1.max(b)
                }
                _ => joined.push((a, b)),
            }
        }
        let windows = joined
            .into_iter()
            .map(|(a, b)| Window { start: a, line: src.line_of(a) - 1, text: shown(&src.text[a..b]) })
            .collect();
        Excerpt { name: src.name.clone(), windows }
    }
}

/// Text a terminal may show: control characters but line feed, tab and carriage return, and DEL,
/// replaced by `?`.
fn shown(text: &str) -> String {
    let bad =
        |c: char| (c.is_ascii_control() && c != '\n' && c != '\t' && c != '\r') || c == '\u{7f}' || super::is_bidi(c);
    text.chars().map(|c| if bad(c) { '?' } else { c }).collect()
}

/// The start of the line `lines` lines above the one holding `offset`.
fn lines_back(bytes: &[u8], offset: usize, lines: usize) -> usize {
    let mut at = offset;
    for k in 0..=lines {
        match bytes[..at].iter().rposition(|&b| b == b'\n') {
            Some(i) if k == lines => return i + 1,
            Some(i) => at = i,
            None => return 0,
        }
    }
    0
}

/// The end (after its line feed) of the line `lines` lines below the one holding `offset`.
fn lines_forward(bytes: &[u8], offset: usize, lines: usize) -> usize {
    let mut at = offset;
    for _ in 0..=lines {
        match bytes[at..].iter().position(|&b| b == b'\n') {
            Some(i) => at += i + 1,
            None => return bytes.len(),
        }
    }
    at
}

impl SourceCode for Excerpt {
    fn read_span<'a>(
        &'a self,
        span: &SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn SpanContents<'a> + 'a>, MietteError> {
        let (start, end) = (span.offset(), span.offset() + span.len());
        let w = self
            .windows
            .iter()
            .find(|w| w.start <= start && end <= w.start + w.text.len())
            .ok_or(MietteError::OutOfBounds)?;
        let inner: SourceSpan = (start - w.start, span.len()).into();
        let c = w.text.as_str().read_span(&inner, context_lines_before, context_lines_after)?;
        Ok(Box::new(MietteSpanContents::new_named(
            self.name.clone(),
            c.data(),
            (c.span().offset() + w.start, c.span().len()).into(),
            c.line() + w.line,
            c.column(),
            c.line_count() + w.line,
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_start_and_end_at_lines() {
        let text = "a\nbb\nccc\ndddd\ne\nf\ng\nh\n";
        assert_eq!(lines_back(text.as_bytes(), 6, 0), 5);
        assert_eq!(lines_back(text.as_bytes(), 6, 1), 2);
        assert_eq!(lines_back(text.as_bytes(), 6, 5), 0);
        assert_eq!(lines_forward(text.as_bytes(), 6, 0), 9);
        assert_eq!(lines_forward(text.as_bytes(), 6, 1), 14);
        assert_eq!(lines_forward(text.as_bytes(), 6, 50), text.len());
    }

    #[test]
    fn a_window_reads_as_the_whole_file() {
        let text: String = (0..300).map(|i| format!("line {i} \u{1b}x\n")).collect();
        let src = SourceFile::new("f.arm", text.clone());
        let full = shown(&text);
        for (a, b) in [(0, 4), (130, 135), (2000, 2010), (text.len() - 3, text.len())] {
            let e = Excerpt::new(&src, [(a, b)].into_iter());
            let span: SourceSpan = (a, b - a).into();
            let got = e.read_span(&span, 1, 1).unwrap();
            let want = full.as_str().read_span(&span, 1, 1).unwrap();
            assert_eq!(got.data(), want.data());
            assert_eq!(got.span(), want.span());
            assert_eq!((got.line(), got.column(), got.line_count()), (want.line(), want.column(), want.line_count()));
        }
    }
}
