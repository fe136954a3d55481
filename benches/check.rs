//! Rendering diagnostics for the terminal. Run with `cargo bench --bench check`. The front end's
//! own benchmarks (lexing, parsing, checking) are in `lang/benches/front_end.rs`.

use armc_lang::{front_end, SourceFile};

// The same allocator as the armc binary.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    divan::main();
}

/// Rendering 20,000 warnings of one file for the terminal (issue 13: 16,000 took 22 s),
/// every one in full as with `--all-warnings`.
#[divan::bench(sample_count = 10)]
fn render_20000_diagnostics(b: divan::Bencher) {
    const N: usize = 20_000;
    let mut src = String::from("PROC main()\n");
    for i in 0..N {
        src.push_str(&format!("  VAR unused{i} = {i}mm\n"));
    }
    src.push_str("END\n");
    let file = SourceFile::new("unused.arm", src);
    let diagnostics = front_end(&file).diagnostics;
    assert_eq!(diagnostics.len(), N);
    let renderer = armc::output::diag::Renderer::new(false);
    b.bench(|| diagnostics.iter().map(|d| renderer.render(divan::black_box(d), &file).len()).sum::<usize>());
}
