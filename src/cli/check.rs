//! `armc check`: every diagnostic of every file, for people or as JSON.

use super::args::{Format, ProgramOpts};
use super::exit::ExitCode;
use super::program::{compile_and_plan, read_program};
use super::render::print_diagnostics;
use armc::output::diag;
use armc_lang::{Diagnostic, SourceFile};
use std::path::{Path, PathBuf};

/// The result of checking one file.
struct FileResult {
    source: SourceFile,
    diagnostics: Vec<Diagnostic>,
    io_error: bool,
}

fn check_one(path: &Path, program: &ProgramOpts) -> FileResult {
    match read_program(path) {
        Err(e) => FileResult {
            source: SourceFile::new(path.display().to_string(), ""),
            diagnostics: vec![Diagnostic::whole_file(armc_lang::Code::E001, e.to_string())],
            io_error: true,
        },
        Ok(source) => {
            let outcome = compile_and_plan(&source, path, program);
            FileResult { diagnostics: outcome.diagnostics, io_error: outcome.io_error, source }
        }
    }
}

pub fn check(files: Vec<PathBuf>, format: Format, program: &ProgramOpts) -> ExitCode {
    let results: Vec<FileResult> = files.iter().map(|p| check_one(p, program)).collect();
    let mut status = ExitCode::Success;
    let (mut ok, mut bad) = (0, 0);
    for r in &results {
        let has_errors = r.diagnostics.iter().any(|d| d.is_error());
        if has_errors {
            bad += 1;
        } else {
            ok += 1;
        }
        status = status.max(if r.io_error {
            ExitCode::UsageOrIo
        } else if has_errors {
            ExitCode::ProgramErrors
        } else {
            ExitCode::Success
        });
    }
    match format {
        Format::Human => {
            for r in &results {
                print_diagnostics(&r.diagnostics, &r.source, program.all_warnings);
            }
            eprintln!("{}", summary_line(results.len(), ok, bad));
        }
        Format::Json => {
            let files: Vec<serde_json::Value> = results
                .iter()
                .map(|r| {
                    serde_json::json!({
                        "file": r.source.name,
                        "ok": !r.diagnostics.iter().any(|d| d.is_error()),
                        "diagnostics": r.diagnostics.iter().map(|d| diag::to_json(d, &r.source)).collect::<Vec<_>>(),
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
