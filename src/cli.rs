//! The command line (see docs/cli.md): argument parsing and the output of each command.

use armc_lang::{front_end, Diagnostic, SourceFile};
use clap::{Parser, Subcommand, ValueEnum};
use std::io::{IsTerminal, Write};

#[derive(Parser)]
#[command(name = "armc", version, about = "Check, plan and run .arm programs for the EEZYbotARM MK2")]
#[command(propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
enum Format {
    /// Diagnostics with source snippets, for people.
    Human,
    /// One JSON object on stdout, for tools.
    Json,
}

#[derive(Subcommand)]
enum Command {
    /// Check programs: syntax, names, types and units. Prints every problem found.
    #[command(after_help = "Exit status: 0 no errors (warnings allowed), 1 errors, 2 usage or I/O error.")]
    Check {
        /// The .arm files to check.
        #[arg(required = true, value_name = "FILE")]
        files: Vec<std::path::PathBuf>,
        /// How to print the diagnostics.
        #[arg(long, value_enum, default_value_t = Format::Human)]
        format: Format,
        /// Robot description: a built-in name or a .toml file (overrides ROBOT in the program).
        #[arg(long, value_name = "NAME-OR-FILE")]
        robot: Option<String>,
    },
}

pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { 2 } else { 0 };
        }
    };
    match cli.command {
        Command::Check { files, format, robot: _ } => check(files, format),
    }
}

fn use_color() -> bool {
    std::env::var_os("NO_COLOR").is_none() && std::io::stderr().is_terminal()
}

/// The result of checking one file.
struct FileResult {
    source: SourceFile,
    diagnostics: Vec<Diagnostic>,
    io_error: bool,
}

fn check_one(path: &std::path::Path) -> FileResult {
    let name = path.display().to_string();
    match std::fs::read(path) {
        Err(e) => FileResult {
            source: SourceFile::new(name.clone(), ""),
            diagnostics: vec![Diagnostic::whole_file(armc_lang::Code::E001, format!("cannot read {name}: {e}"))],
            io_error: true,
        },
        Ok(bytes) => {
            let (source, bad) = SourceFile::from_bytes(name, &bytes);
            let fe = front_end(&source.text, bad);
            FileResult { source, diagnostics: fe.diagnostics, io_error: false }
        }
    }
}

fn check(files: Vec<std::path::PathBuf>, format: Format) -> i32 {
    let results: Vec<FileResult> = files.iter().map(|p| check_one(p)).collect();
    let color = use_color();
    let mut status = 0;
    let (mut ok, mut bad) = (0, 0);
    for r in &results {
        let has_errors = r.diagnostics.iter().any(|d| d.is_error());
        if has_errors {
            bad += 1;
        } else {
            ok += 1;
        }
        status = status.max(if r.io_error { 2 } else if has_errors { 1 } else { 0 });
    }
    match format {
        Format::Human => {
            let mut err = std::io::stderr().lock();
            for r in &results {
                for d in &r.diagnostics {
                    let _ = write!(err, "{}", d.render(&r.source, color));
                }
            }
            let _ = writeln!(err, "{}", summary_line(results.len(), ok, bad));
        }
        Format::Json => {
            let files: Vec<serde_json::Value> = results
                .iter()
                .map(|r| {
                    serde_json::json!({
                        "file": r.source.name,
                        "ok": !r.diagnostics.iter().any(|d| d.is_error()),
                        "diagnostics": r.diagnostics.iter().map(|d| d.to_json(&r.source)).collect::<Vec<_>>(),
                    })
                })
                .collect();
            let out = serde_json::json!({ "files": files });
            println!("{out}");
            eprintln!("{}", summary_line(results.len(), ok, bad));
        }
    }
    status
}

fn summary_line(total: usize, ok: usize, bad: usize) -> String {
    format!("{total} file{}: {ok} ok, {bad} with errors", if total == 1 { "" } else { "s" })
}
