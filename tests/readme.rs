//! The README's excerpt of the generated code is the committed snapshot's text, so it cannot go
//! stale: each run of lines between `...` markers appears in `tests/snapshots/iha_manipulator.rs`
//! contiguously, and the runs appear in order. (The README's Rust blocks that compile are run by
//! `cargo test --doc`, see `src/lib.rs`.)

/// The lines of the README's `rust,ignore` block under "What the generated code looks like",
/// split at the `...` lines.
fn excerpt_runs(readme: &str) -> Vec<Vec<String>> {
    let start = readme.find("### What the generated code looks like").expect("the README section");
    let block = readme[start..].split("```rust,ignore\n").nth(1).expect("the excerpt block");
    let block = block.split("\n```").next().expect("the excerpt's end");
    let mut runs = vec![Vec::new()];
    for line in block.lines() {
        if line.trim() == "..." {
            runs.push(Vec::new());
        } else {
            runs.last_mut().expect("a run").push(line.to_string());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// Where `run` starts in `lines` at or after `from`, if it appears there contiguously.
fn find_run(lines: &[&str], run: &[String], from: usize) -> Option<usize> {
    (from..lines.len().saturating_sub(run.len() - 1))
        .find(|&i| run.iter().zip(&lines[i..]).all(|(a, b)| a == b))
}

#[test]
fn readme_excerpt_is_the_snapshot() {
    let root = env!("CARGO_MANIFEST_DIR");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).unwrap();
    let snapshot = std::fs::read_to_string(format!("{root}/tests/snapshots/iha_manipulator.rs")).unwrap();
    let lines: Vec<&str> = snapshot.lines().collect();
    let runs = excerpt_runs(&readme);
    assert!(runs.len() >= 3 && runs.iter().map(Vec::len).sum::<usize>() >= 20, "{runs:?}");
    let mut at = 0;
    for run in &runs {
        match find_run(&lines, run, at) {
            Some(i) => at = i + run.len(),
            None => panic!("README excerpt not in the snapshot (in this order):\n{}", run.join("\n")),
        }
    }
    // Negative control: a changed constant is not found.
    let mut wrong = runs[0].clone();
    wrong[1] = wrong[1].replace("2.0735050579281933", "2.0735050579281934");
    assert_ne!(wrong, runs[0]);
    assert!(find_run(&lines, &wrong, 0).is_none());
}
