//! The exit status of every command (cli.md's "Exit status").

/// How a command ended. Ordered by severity: checking several files ends with the worst.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum ExitCode {
    /// 0: done; warnings allowed.
    Success,
    /// 1: the program has errors (diagnostics), or a point cannot be reached.
    ProgramErrors,
    /// 2: a usage error, or a file that cannot be read or written.
    UsageOrIo,
    /// 3: the run stopped on a fault (following error, refusal, firmware fault, lost link, Ctrl-C).
    ExecutionFault,
}

impl ExitCode {
    pub fn code(self) -> u8 {
        match self {
            ExitCode::Success => 0,
            ExitCode::ProgramErrors => 1,
            ExitCode::UsageOrIo => 2,
            ExitCode::ExecutionFault => 3,
        }
    }
}

impl From<ExitCode> for std::process::ExitCode {
    fn from(e: ExitCode) -> Self {
        std::process::ExitCode::from(e.code())
    }
}
