//! `armc`: check, plan and run `.arm` robot programs.

mod cli;
mod files;

// mimalloc: the front end and the planner allocate many small nodes; it makes `check` ~30% faster.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    std::process::exit(cli::main());
}
