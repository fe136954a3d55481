//! `SCENE "file"`: where it may stand, what the program records, and that it is a keyword.

use armc_lang::{front_end, Code, SourceFile};

fn front(src: &str) -> armc_lang::FrontEnd {
    front_end(&SourceFile::new("t.arm", src))
}

#[test]
fn scene_is_recorded_with_the_span_of_its_name() {
    let src = "PROGRAM p\nROBOT \"eezybot-mk2\"\nSCENE \"cells/pick.toml\"\nPROC main()\nEND\n";
    let f = front(src);
    assert_eq!(f.diagnostics, vec![]);
    let (name, span) = f.program.scene.clone().unwrap();
    assert_eq!(name, "cells/pick.toml");
    assert_eq!(&src[span.start..span.end], "\"cells/pick.toml\"");
    assert_eq!(f.program.robot.unwrap().0, "eezybot-mk2");
    // Before ROBOT is as good, and case does not matter.
    assert_eq!(front("scene \"a.toml\"\nROBOT \"eezybot-mk2\"\nPROC main()\nEND\n").program.scene.unwrap().0, "a.toml");
    assert_eq!(front("PROC main()\nEND\n").program.scene, None);
}

#[test]
fn scene_comes_once_before_the_declarations() {
    let codes = |src: &str| front(src).diagnostics.iter().map(|d| d.code).collect::<Vec<_>>();
    let twice = front("SCENE \"a.toml\"\nSCENE \"b.toml\"\nPROC main()\nEND\n");
    assert_eq!(twice.diagnostics.iter().map(|d| d.code).collect::<Vec<_>>(), vec![Code::E100]);
    assert!(twice.diagnostics[0].message.contains("SCENE must come before every declaration, once"));
    assert_eq!(twice.program.scene.unwrap().0, "a.toml");
    assert_eq!(codes("PROC main()\nEND\nSCENE \"a.toml\"\n"), vec![Code::E100]);
    assert_eq!(codes("SCENE cell\nPROC main()\nEND\n"), vec![Code::E100]);
    assert_eq!(codes("SCENE\nPROC main()\nEND\n"), vec![Code::E100]);
    // A keyword: not a name.
    assert!(codes("PROC main()\n  VAR scene = 1\nEND\n").contains(&Code::E100));
}
