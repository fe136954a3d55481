//! The docs' samples are what armc prints. Every fenced block of README.md and docs/*.md that
//! starts with `$ armc …` is run, command by command, and its output compared with what follows
//! the command in the block, line for line (stderr, then stdout, as a terminal shows them). A
//! line `...` marks a sample as abridged: the lines before it must open the output and the lines
//! after it close it. The wall time of a twin's run (`simulated in 0.46 s (64x real time)`)
//! varies with the machine and is not compared.
//!
//! The commands run in a folder of their own where `examples/`, `robots/` and `tests/` are the
//! workspace's, and where each ```arm block of the same document whose first line is a comment
//! naming a file (`// pick.arm`) has been written to that file, in the document's order (a later
//! block of the same name replaces it). Files a document describes in words are made by
//! [`described_files`].
//!
//! A block after the comment `<!-- messages of: armc check ARGS -->` lists diagnostics as
//! `CODE: message`: each must be one of those `armc check --format json ARGS` gives.

use crate::common::root;
use std::path::Path;
use std::process::Command;

struct Block {
    /// The block's language (`arm`, `text`, ``), and its first line's number in the document.
    lang: String,
    line: usize,
    body: Vec<String>,
    /// The comment before it, if it is the `messages of` kind: its ARGS.
    messages_of: Option<String>,
}

fn blocks(text: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut open: Option<Block> = None;
    let mut last_comment: Option<String> = None;
    for (n, l) in text.lines().enumerate() {
        match open.as_mut() {
            Some(_) if l.trim_start().starts_with("```") => out.extend(open.take()),
            Some(b) => b.body.push(l.to_string()),
            None if l.trim_start().starts_with("```") => {
                let lang = l.trim_start().trim_start_matches('`').trim().to_string();
                open = Some(Block { lang, line: n + 2, body: Vec::new(), messages_of: last_comment.take() });
            }
            None if !l.trim().is_empty() => {
                last_comment = l
                    .trim()
                    .strip_prefix("<!-- messages of: armc check ")
                    .and_then(|r| r.strip_suffix("-->"))
                    .map(|a| a.trim().to_string());
            }
            None => {}
        }
    }
    out
}

/// The file an ```arm block writes: its first line `// NAME.arm …`.
fn named(b: &Block) -> Option<&str> {
    let first = b.body.first()?.strip_prefix("// ")?;
    let name = first.split_whitespace().next()?.trim_end_matches([',', ':']);
    (b.lang == "arm" && name.ends_with(".arm")).then_some(name)
}

/// What a document says in words about files its samples use.
fn described_files(doc: &str, dir: &Path) {
    if doc == "docs/language.md" {
        // "`cell/cell3.toml` is a copy of the MK2's file whose HOME has an elbow angle of −50°",
        // named by `cell/pick.arm`'s ROBOT.
        let mk2 = std::fs::read_to_string(root().join("robots/eezybot-mk2.toml")).unwrap();
        let bad = mk2.replace("joints_deg = [0.0, 90.0, -90.0]", "joints_deg = [0.0, 90.0, -50.0]");
        assert_ne!(bad, mk2, "the MK2's HOME line moved: update this test");
        std::fs::create_dir_all(dir.join("cell")).unwrap();
        let bad = bad.replace("\"eezybot-mk2.simtwo.xml\"", "\"../robots/eezybot-mk2.simtwo.xml\"");
        std::fs::write(dir.join("cell/cell3.toml"), bad).unwrap();
        // The program, of which the sample shows its first lines.
        let pick = "PROGRAM pick\nROBOT \"cell3.toml\"\n\nPROC main()\n  MOVJ HOME\nEND\n";
        std::fs::write(dir.join("cell/pick.arm"), pick).unwrap();
    }
}

fn run(dir: &Path, args: &[&str]) -> (String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_armc"))
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .output()
        .expect("armc runs");
    (String::from_utf8_lossy(&o.stderr).into_owned(), String::from_utf8_lossy(&o.stdout).into_owned())
}

/// A line as compared: trailing blanks dropped, a twin run's wall time left out.
fn norm(l: &str) -> String {
    let l = l.trim_end();
    match (l.find(" simulated in "), l.rfind("x real time)")) {
        (Some(a), Some(_)) => format!("{} simulated in …", &l[..a]),
        _ => l.to_string(),
    }
}

fn compare(doc: &str, b: &Block, cmd: &str, shown: &[String], printed: &str) {
    let printed: Vec<String> = printed.lines().map(norm).collect();
    let shown: Vec<String> = shown.iter().map(|l| norm(l)).collect();
    let explain =
        || format!("{doc}:{} `{cmd}` shows:\n{}\narmc prints:\n{}", b.line, shown.join("\n"), printed.join("\n"));
    match shown.iter().position(|l| l.trim() == "...") {
        None => assert_eq!(printed, shown, "{}", explain()),
        Some(k) => {
            let (head, tail) = (&shown[..k], &shown[k + 1..]);
            assert!(printed.len() >= head.len() + tail.len(), "{}", explain());
            assert_eq!(&printed[..head.len()], head, "{}", explain());
            assert_eq!(&printed[printed.len() - tail.len()..], tail, "{}", explain());
        }
    }
}

fn check_document(doc: &str) -> usize {
    let text = std::fs::read_to_string(root().join(doc)).unwrap();
    let dir = std::env::temp_dir().join(format!("armc-docs-{}-{}", std::process::id(), doc.replace('/', "_")));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for d in ["examples", "robots", "tests"] {
        std::os::unix::fs::symlink(root().join(d), dir.join(d)).unwrap();
    }
    described_files(doc, &dir);
    let mut samples = 0;
    for b in blocks(&text) {
        if let Some(name) = named(&b) {
            let path = dir.join(name);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, b.body.join("\n") + "\n").unwrap();
            continue;
        }
        if let Some(args) = &b.messages_of {
            let mut argv = vec!["check", "--format", "json"];
            argv.extend(args.split_whitespace());
            let (_, out) = run(&dir, &argv);
            let v: serde_json::Value =
                serde_json::from_str(&out).unwrap_or_else(|e| panic!("{doc}:{} {e}: {out}", b.line));
            let given: Vec<String> = v["files"]
                .as_array()
                .unwrap()
                .iter()
                .flat_map(|f| f["diagnostics"].as_array().unwrap().iter())
                .map(|d| format!("{}: {}", d["code"].as_str().unwrap(), d["message"].as_str().unwrap()))
                .collect();
            for l in b.body.iter().filter(|l| !l.trim().is_empty()) {
                assert!(
                    given.contains(l),
                    "{doc}:{} shows\n{l}\n`armc check {args}` gives\n{}",
                    b.line,
                    given.join("\n")
                );
            }
            samples += 1;
            continue;
        }
        if !b.body.first().is_some_and(|l| l.starts_with("$ armc ")) {
            continue;
        }
        // The block's commands, each with the lines that follow it.
        let mut cmds: Vec<(String, Vec<String>)> = Vec::new();
        for l in &b.body {
            match l.strip_prefix("$ ") {
                Some(c) => cmds.push((c.to_string(), Vec::new())),
                None => cmds.last_mut().unwrap().1.push(l.clone()),
            }
        }
        for (cmd, shown) in cmds {
            // A command on the real arm needs the arm: shown, not run.
            if cmd.contains("--port") {
                assert!(shown.is_empty(), "{doc}:{} shows an output of the real arm: {cmd}", b.line);
                continue;
            }
            let args: Vec<&str> = cmd.split_whitespace().skip(1).collect();
            let (err, out) = run(&dir, &args);
            compare(doc, &b, &cmd, &shown, &(err + &out));
            samples += 1;
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    samples
}

#[test]
fn every_armc_sample_in_the_readme_and_the_docs_is_what_armc_prints() {
    let mut docs = vec!["README.md".to_string()];
    for e in std::fs::read_dir(root().join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") {
            docs.push(format!("docs/{}", p.file_name().unwrap().to_string_lossy()));
        }
    }
    docs.sort();
    let counts: Vec<(String, usize)> = docs.iter().map(|d| (d.clone(), check_document(d))).collect();
    let count = |d: &str| counts.iter().find(|(n, _)| n == d).map_or(0, |c| c.1);
    // The samples this test knows are there (a sample that stops starting with `$ armc` would
    // silently leave the test).
    assert!(count("README.md") >= 2, "{counts:?}");
    assert!(count("docs/language.md") >= 8, "{counts:?}");
}
