//! `armc`: check, plan and run `.arm` robot programs.

mod cli;

fn main() {
    std::process::exit(cli::main());
}
