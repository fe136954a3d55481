//! No input panics the front end: arbitrary bytes, mutated example programs, and every
//! diagnostic they produce renders (terminal and JSON) without panicking either.

use armc::output::diag::{render, to_json};
use armc_lang::{front_end, SourceFile};
use proptest::prelude::*;

fn run(bytes: &[u8]) {
    let file = SourceFile::from_bytes("fuzz.arm", bytes);
    let fe = front_end(&file);
    for d in &fe.diagnostics {
        let _ = render(d, &file, false);
        let j = to_json(d, &file);
        assert!(j["code"].is_string());
        if let Some(span) = d.span {
            assert!(span.start <= span.end && span.end <= file.text.len() + 1, "{d:?}");
        }
    }
}

fn examples() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");
    let mut out = Vec::new();
    for sub in ["", "errors"] {
        for e in std::fs::read_dir(format!("{dir}/{sub}")).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "arm") {
                out.push(std::fs::read_to_string(p).unwrap());
            }
        }
    }
    out.sort();
    out
}

/// Pieces of the language to splice into programs.
const FRAGMENTS: &[&str] = &[
    "(",
    ")",
    "\"",
    "\n",
    "END",
    "IF",
    "THEN",
    "PROC",
    "FUNC",
    "MOVJ",
    "MOVC",
    ",",
    "=",
    "%",
    "mm",
    " deg",
    "1e999",
    ".",
    "-",
    "NOT",
    "//",
    "\\",
    "ELSE",
    "FOR i = 0 TO",
    "RETURN",
    "ZONE=",
    "FINE",
    "é",
    "\0",
    "\r\n",
];

#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize, usize),
    Insert(usize, usize),
    Duplicate(usize, usize),
    Flip(usize, u8),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1..40usize).prop_map(|(a, n)| Mutation::Delete(a, n)),
        (any::<usize>(), 0..FRAGMENTS.len()).prop_map(|(a, f)| Mutation::Insert(a, f)),
        (any::<usize>(), 1..200usize).prop_map(|(a, n)| Mutation::Duplicate(a, n)),
        (any::<usize>(), any::<u8>()).prop_map(|(a, b)| Mutation::Flip(a, b)),
    ]
}

fn apply(mut bytes: Vec<u8>, muts: &[Mutation]) -> Vec<u8> {
    for m in muts {
        let len = bytes.len().max(1);
        match *m {
            Mutation::Delete(a, n) => {
                let a = a % len;
                let b = (a + n).min(bytes.len());
                if a < b {
                    bytes.drain(a..b);
                }
            }
            Mutation::Insert(a, f) => {
                let a = a % (bytes.len() + 1);
                bytes.splice(a..a, FRAGMENTS[f].bytes());
            }
            Mutation::Duplicate(a, n) => {
                let a = a % len;
                let b = (a + n).min(bytes.len());
                if a < b {
                    let piece = bytes[a..b].to_vec();
                    bytes.splice(b..b, piece);
                }
            }
            Mutation::Flip(a, x) => {
                if !bytes.is_empty() {
                    let i = a % bytes.len();
                    bytes[i] ^= x;
                }
            }
        }
    }
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
        run(&bytes);
    }

    #[test]
    fn arbitrary_text_never_panics(text in "[ -~\\n\\t]{0,1500}") {
        run(text.as_bytes());
    }

    #[test]
    fn mutated_examples_never_panic(which in any::<usize>(), muts in proptest::collection::vec(mutation(), 1..8)) {
        let ex = examples();
        let src = ex[which % ex.len()].clone().into_bytes();
        run(&apply(src, &muts));
    }
}

#[test]
fn malformed_inputs_a_user_would_type() {
    let cases: &[(&str, &str)] = &[
        ("PROC main()\n  MOVL\nEND\n", "E100"),
        ("PROC main()\n  PRINT \"oops\nEND\n", "E103"),
        ("PROC main()\n  WAIT 90 deg\nEND\n", "E102"),
        ("PROC main()\n  WAIT 10furlongs\nEND\n", "E102"),
        ("", "E210"),
    ];
    for (src, code) in cases {
        let fe = front_end(&SourceFile::new("t.arm", *src));
        assert!(fe.diagnostics.iter().any(|d| d.code.as_str() == *code), "{src:?}: {:?}", fe.diagnostics);
    }
    let deep = format!("PROC main()\n  WAIT {}1s{}\nEND\n", "(".repeat(400), ")".repeat(400));
    assert_eq!(front_end(&SourceFile::new("t.arm", deep)).diagnostics.len(), 1);
    let file = SourceFile::from_bytes("bin", &[0x7f, b'E', b'L', b'F', 0xff, 0xfe, 0, 1, 2]);
    let fe = front_end(&file);
    assert_eq!(fe.diagnostics.len(), 1);
    assert_eq!(fe.diagnostics[0].code.as_str(), "E100");
}

use crate::common;

fn codes_of(src: &str) -> Vec<&'static str> {
    front_end(&SourceFile::new("t.arm", src)).diagnostics.iter().map(|d| d.code.as_str()).collect()
}

fn nested_ifs(n: usize) -> String {
    format!("PROC main()\n{}  PRINT 1\n{}END\n", "IF TRUE THEN\n".repeat(n), "END\n".repeat(n))
}

#[test]
fn nesting_is_bounded_before_any_tree_is_built() {
    let limit = armc_lang::nesting::MAX_BLOCK_DEPTH;
    // PROC main() is the first block.
    assert_eq!(codes_of(&nested_ifs(limit - 1)), Vec::<&str>::new());
    assert_eq!(codes_of(&nested_ifs(limit)), vec!["E104"]);
    assert_eq!(codes_of(&nested_ifs(70_000)), vec!["E104"]);

    let parens = |n: usize| format!("PROC main()\n  WAIT {}1s{}\nEND\n", "(".repeat(n), ")".repeat(n));
    let negs = |n: usize| format!("PROC main()\n  PRINT {}1\nEND\n", "- ".repeat(n));
    let max = armc_lang::lexer::MAX_NESTING;
    for make in [&parens as &dyn Fn(usize) -> String, &negs] {
        assert_eq!(codes_of(&make(max)), Vec::<&str>::new());
        assert_eq!(codes_of(&make(max + 1)), vec!["E104"]);
        assert_eq!(codes_of(&make(70_000)), vec!["E104"]);
    }
}

#[test]
fn seventy_thousand_nested_ifs_end_the_binary_with_e104() {
    let path = common::tmp("robust", "deep.arm");
    std::fs::write(&path, nested_ifs(70_000)).unwrap();
    let start = std::time::Instant::now();
    let out = common::armc(&["check", "--format", "json", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", common::stderr(&out));
    assert!(common::stdout(&out).contains("\"E104\""), "{}", common::stdout(&out));
    assert!(start.elapsed().as_secs() < 20);
}

#[test]
fn a_byte_order_mark_is_skipped() {
    let src = "\u{FEFF}PROC main()\n  PRINT 1\nEND\n";
    assert_eq!(codes_of(src), Vec::<&str>::new());
    // Spans still count the mark's bytes: an error on line 2 is at its place in the file.
    let fe = front_end(&SourceFile::new("t.arm", "\u{FEFF}PROC main()\n  PRINT nowhere\nEND\n"));
    let span = fe.diagnostics[0].span.unwrap();
    assert_eq!(&fe.diagnostics[0].code.as_str(), &"E200");
    assert_eq!(&"\u{FEFF}PROC main()\n  PRINT nowhere\nEND\n"[span.start..span.end], "nowhere");
}

#[test]
fn fk_and_ik_take_numbers_with_units_and_refuse_nan_and_infinities() {
    for args in
        [&["fk", "0deg", "90deg", "-90deg"][..], &["fk", "0", "90", "-90"], &["fk", "0", "1.5707963268rad", "-90"]]
    {
        let out = common::armc(args);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {}", common::stderr(&out));
        assert_eq!(common::stdout(&out).trim(), "234.000 0.000 227.000", "{args:?}");
    }
    let a = common::armc(&["ik", "200mm", "0mm", "100mm"]);
    let b = common::armc(&["ik", "20cm", "0", "100", "--robot", "eezybot-mk2"]);
    assert_eq!(a.status.code(), Some(0), "{}", common::stderr(&a));
    assert_eq!(common::stdout(&a), common::stdout(&b));
    for args in [
        &["fk", "nan", "90", "-90"][..],
        &["fk", "0", "inf", "-90"],
        &["fk", "0", "90", "-90mm"],
        &["ik", "200", "0", "1e400mm"],
    ] {
        let out = common::armc(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(common::stderr(&out).contains("is not a finite number"), "{args:?}: {}", common::stderr(&out));
        assert!(common::stdout(&out).is_empty());
    }
}

#[test]
fn plan_dt_is_at_least_a_tenth_of_a_millisecond() {
    let program = common::tmp("robust", "dt.arm");
    std::fs::write(&program, "PROC main()\n  WAIT 0.01s\nEND\n").unwrap();
    let p = program.to_str().unwrap();
    for dt in ["1e-300s", "0.09ms"] {
        let out = common::armc(&["plan", p, "--dt", dt]);
        assert_eq!(out.status.code(), Some(2), "{dt}");
        assert!(common::stderr(&out).contains("at least 0.1ms"), "{}", common::stderr(&out));
    }
    let out = common::armc(&["plan", p, "--dt", "0.1ms"]);
    assert_eq!(out.status.code(), Some(0), "{}", common::stderr(&out));
}

/// Runs armc and returns its exit code and the highest peak resident memory (VmHWM, kB) seen
/// while it ran (Linux: read from /proc every few milliseconds).
#[cfg(target_os = "linux")]
fn peak_rss_kb(args: &[&str]) -> (Option<i32>, u64) {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_armc"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("armc runs");
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak = 0;
    loop {
        if let Ok(text) = std::fs::read_to_string(&status_file) {
            if let Some(kb) = text.lines().find_map(|l| l.strip_prefix("VmHWM:")) {
                peak = peak.max(kb.trim().trim_end_matches("kB").trim().parse().unwrap_or(0));
            }
        }
        if let Some(status) = child.try_wait().unwrap() {
            return (status.code(), peak);
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

#[cfg(target_os = "linux")]
#[test]
fn endless_loops_end_in_e401_within_bounded_memory() {
    let empty = common::tmp("robust", "empty_loop.arm");
    std::fs::write(&empty, "PROC main()\n  WHILE TRUE DO\n  END\nEND\n").unwrap();
    let start = std::time::Instant::now();
    let (code, kb) = peak_rss_kb(&["check", empty.to_str().unwrap()]);
    assert_eq!(code, Some(1));
    assert!(kb > 0 && kb < 100_000, "an empty endless loop peaked at {kb} kB");
    assert!(start.elapsed().as_secs() < 30);

    let moving = common::tmp("robust", "moving_loop.arm");
    std::fs::write(&moving, "PROC main()\n  LOOP\n    MOVJ HOME\n  END\nEND\n").unwrap();
    let (code, kb) = peak_rss_kb(&["check", moving.to_str().unwrap()]);
    assert_eq!(code, Some(1));
    // 150,000 motions at most (E401): a few hundred bytes each.
    assert!(kb > 0 && kb < 100_000, "an endless loop with a move peaked at {kb} kB");
    let out = common::armc(&["check", "--format", "json", moving.to_str().unwrap()]);
    assert!(common::stdout(&out).contains("more than 150000 motions"), "{}", common::stdout(&out));
}

#[test]
fn control_characters_reach_the_terminal_escaped() {
    let program = common::tmp("robust", "esc.arm");
    std::fs::write(
        &program,
        "PROC main()\n  PRINT \"a\u{1b}[31mred\u{7}\tb\"\n  ASSERT FALSE, \"x\u{1b}]0;t\u{7}\"\nEND\n",
    )
    .unwrap();
    let out = common::armc(&["check", program.to_str().unwrap()]);
    let err = common::stderr(&out);
    assert_eq!(out.status.code(), Some(1));
    assert!(!err.contains('\u{1b}') && !err.contains('\u{7}'), "{err:?}");
    assert!(err.contains("x\\u{1b}]0;t\\u{7}"), "{err}");

    std::fs::write(&program, "PROC main()\n  PRINT \"a\u{1b}[31mred\u{7}\tb\"\nEND\n").unwrap();
    let out = common::armc(&["plan", program.to_str().unwrap()]);
    let err = common::stderr(&out);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.contains("a\\u{1b}[31mred\\u{7}\tb"), "{err:?}");
    assert_eq!(armc::output::diag::escape_controls("a\nb\tc\u{7f}"), "a\nb\tc\\u{7f}");
}
