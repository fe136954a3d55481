//! What the commands show on the terminal: diagnostics, notes, a progress bar.

use armc::output::diag::{for_terminal, summarised, Renderer, Shown};
use armc_lang::{Diagnostic, SourceFile};
use std::io::{IsTerminal, Write};

/// Colour on a terminal, unless `NO_COLOR` is set.
pub fn use_color() -> bool {
    std::env::var_os("NO_COLOR").is_none() && std::io::stderr().is_terminal()
}

/// Prints a program's diagnostics on stderr: with `all_warnings` every one, else the first
/// three warnings of each code and a line counting the rest.
pub fn print_diagnostics(diagnostics: &[Diagnostic], source: &SourceFile, all_warnings: bool) {
    let renderer = Renderer::new(use_color());
    let mut err = std::io::BufWriter::new(std::io::stderr().lock());
    for shown in summarised(diagnostics, all_warnings) {
        let text = match shown {
            // Control characters in the program (ESC, BEL, …) are shown escaped, never sent raw.
            Shown::Diagnostic(d) => renderer.render(&for_terminal(d), source),
            Shown::More { code, count } => Shown::more_line(code, count),
        };
        let _ = err.write_all(text.as_bytes());
    }
    let _ = err.flush();
}

/// Prints a diagnostic that belongs to no source text.
pub fn print_plain(d: &Diagnostic) {
    let empty = SourceFile::new("", "");
    eprint!("{}", Renderer::new(use_color()).render(&for_terminal(d), &empty));
}

/// Prints an E001 (a file that cannot be read or written).
pub fn print_io(message: impl Into<String>) {
    print_plain(&Diagnostic::whole_file(armc_lang::Code::E001, message));
}

/// A progress bar on a terminal, nothing elsewhere.
pub fn progress_bar(what: &str, len: u64) -> Option<indicatif::ProgressBar> {
    std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(len);
        b.set_style(
            indicatif::ProgressStyle::with_template(&format!("{{spinner}} {what} {{bar:40}} {{msg}}"))
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    })
}

/// A line for the person watching: above the progress bar if there is one.
pub fn say(bar: &Option<indicatif::ProgressBar>, text: &str) {
    match bar {
        Some(b) => b.println(text),
        None => eprintln!("{text}"),
    }
}
